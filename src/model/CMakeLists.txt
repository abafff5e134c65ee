ilme_layer(model DEPS glm::glm)
