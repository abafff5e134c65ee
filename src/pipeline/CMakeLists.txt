ilme_layer(pipeline DEPS ilme_model ilme_filters ilme_media ilme_markers ilme_sensors ilme_rig ilme_animation ilme_character ilme_synth ilme_export ilme_preview Qt6::Core)
