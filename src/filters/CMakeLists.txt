ilme_layer(filters DEPS ilme_model)
