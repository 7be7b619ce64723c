// Sniffer app (paper Section 5, Firmware): timestamps the injector's dummy
// frames and the APs' ACKs in CPU cycles and streams records to the host. A
// thin shim over peeploc::fw::Sniffer; build with idf.py (docs/firmware.md).
#include "app_shim.h"
#include "board_mac.h"
#include "esp_hal.h"
#include "freertos/FreeRTOS.h"
#include "freertos/semphr.h"
#include "freertos/task.h"
#include "nvs_flash.h"
#include "peeploc/firmware/sniffer.h"

namespace {

constexpr uint8_t kChannel = 1;
// The injector's address, printed by the injector at boot (docs/firmware.md):
// build with idf.py -DPEEPLOC_INJECTOR_MAC=aa:bb:cc:dd:ee:ff.
#ifndef PEEPLOC_INJECTOR_MAC
#error "build the sniffer with -DPEEPLOC_INJECTOR_MAC=<the injector's address> (docs/firmware.md)"
#endif

using App = peeploc::esp::App<peeploc::fw::Sniffer>;

}  // namespace

extern "C" void app_main(void) {
  nvs_flash_init();
  peeploc::esp::EspHal::InitUart();
  // Data frames (the dummies) and, among control frames, only ACKs.
  peeploc::esp::StartWifi(kChannel, WIFI_PROMIS_FILTER_MASK_DATA | WIFI_PROMIS_FILTER_MASK_CTRL,
                          WIFI_PROMIS_CTRL_FILTER_MASK_ACK);
  static App app;
  peeploc::fw::SnifferConfig config;
  config.injector = peeploc::esp::kConfiguredInjectorMac;
  config.channel = kChannel;
  // Time a record by its dummy frame: the ranging instant, which the phone's
  // trajectory is interpolated at (and what the simulator's rows carry).
  config.record_time = peeploc::fw::RecordTime::kDummy;
  static peeploc::fw::Sniffer sniffer(config);
  app.firmware = &sniffer;
  app.lock = xSemaphoreCreateMutex();
  app.hal.SetRxCallback(&peeploc::esp::OnRx<peeploc::fw::Sniffer>, &app);
  while (true) {
    vTaskDelay(pdMS_TO_TICKS(10));  // flush every 10 ms: ~3 records at 300/s
    xSemaphoreTake(app.lock, portMAX_DELAY);
    sniffer.Poll(app.hal.CycleCount());
    sniffer.Flush(app.hal);
    xSemaphoreGive(app.lock);
  }
}
