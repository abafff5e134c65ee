find_package(ZLIB REQUIRED)
ilme_layer(sensors DEPS ilme_model ilme_filters ilme_media Qt6::Core PkgConfig::FFMPEG ZLIB::ZLIB)
