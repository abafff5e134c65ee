ilme_layer(synth DEPS ilme_model ilme_media ilme_markers ilme_sensors ${OpenCV_LIBS} Qt6::Core)
