ilme_layer(character DEPS ilme_model ilme_runtime)
