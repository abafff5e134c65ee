ilme_layer(animation DEPS ilme_model ilme_rig ilme_runtime Qt6::Core)
