set(CMAKE_AUTOMOC ON)
ilme_layer(studio DEPS ilme_model ilme_pipeline Qt6::Widgets Qt6::Multimedia)
