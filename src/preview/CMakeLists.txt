ilme_layer(preview DEPS ilme_model ilme_runtime ilme_character ilme_media Irrlicht::Irrlicht)
