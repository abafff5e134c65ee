ilme_layer(media DEPS ilme_model PkgConfig::FFMPEG)
