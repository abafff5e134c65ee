pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
ilme_layer(sensors DEPS ilme_model ilme_filters ilme_media Qt6::Core PkgConfig::FFMPEG PkgConfig::LIBZIP)
