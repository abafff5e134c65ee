ilme_layer(preview DEPS ilme_model ilme_runtime ilme_character ilme_rig ilme_export ilme_media
           Irrlicht::Irrlicht)
# Irrlicht 1.8's headers do not compile as C++20 (irrXML.h declares constructors as template-ids),
# so this layer is built as C++17; its public headers do not include Irrlicht.
set_target_properties(ilme_preview PROPERTIES CXX_STANDARD 17)
