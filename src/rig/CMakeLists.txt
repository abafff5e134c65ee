ilme_layer(rig DEPS ilme_model ilme_filters ilme_markers Qt6::Core)
