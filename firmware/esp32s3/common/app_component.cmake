# The `main` component of the injector and sniffer apps (included from their
# main/CMakeLists.txt): main.cc over peeploc_firmware_core and the ESP-IDF
# parts both use.
idf_component_register(SRCS "main.cc"
                       INCLUDE_DIRS "../../common"
                       REQUIRES peeploc_firmware_core esp_wifi esp_timer esp_hw_support nvs_flash driver)
# The injector's address (docs/firmware.md): idf.py -DPEEPLOC_INJECTOR_MAC=aa:bb:cc:dd:ee:ff.
# Required by the sniffer; optional for the injector (default: derived from its base MAC).
if(DEFINED PEEPLOC_INJECTOR_MAC)
  target_compile_definitions(${COMPONENT_LIB} PRIVATE PEEPLOC_INJECTOR_MAC="${PEEPLOC_INJECTOR_MAC}")
endif()
