set(CMAKE_AUTOMOC ON)
# The layout of the main window and of every pane is a Qt Designer form in ui/ (the design card);
# `#include "ui_NAME.h"` in a source makes AUTOUIC compile ui/NAME.ui.
set(CMAKE_AUTOUIC ON)
ilme_layer(studio DEPS ilme_model ilme_pipeline Qt6::Widgets Qt6::Multimedia)
file(GLOB studio_forms CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/ui/*.ui")
target_sources(ilme_studio PRIVATE ${studio_forms})
set_target_properties(ilme_studio PROPERTIES AUTOUIC_SEARCH_PATHS "${PROJECT_SOURCE_DIR}/ui")
