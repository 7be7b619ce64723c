# The sniffer app's main component: the one both apps share.
include(${CMAKE_CURRENT_LIST_DIR}/../../common/app_component.cmake)
