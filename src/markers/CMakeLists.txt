ilme_layer(markers DEPS ilme_model ilme_media ${OpenCV_LIBS} Qt6::Core Threads::Threads)
