ilme_layer(export DEPS ilme_model ilme_animation ilme_character ilme_rig ilme_runtime Qt6::Core)
