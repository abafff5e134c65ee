ilme_layer(model DEPS glm::glm)
target_compile_definitions(ilme_model PRIVATE ILME_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
