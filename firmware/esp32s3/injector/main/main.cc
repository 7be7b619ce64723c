// Injector app (paper Section 5, Firmware): probe requests, beacons above
// -60 dBm into the AP table, dummy frames on the scheduler's plan. A thin shim
// over peeploc::fw::Injector; build with idf.py (docs/firmware.md).
#include <cstdio>

#include "app_shim.h"
#include "board_mac.h"
#include "esp_hal.h"
#include "freertos/FreeRTOS.h"
#include "freertos/semphr.h"
#include "freertos/task.h"
#include "nvs_flash.h"
#include "peeploc/firmware/injector.h"

namespace {

constexpr uint8_t kChannel = 1;  // the deployment's channel (docs/firmware.md)

using App = peeploc::esp::App<peeploc::fw::Injector>;

}  // namespace

extern "C" void app_main(void) {
  nvs_flash_init();
  static App app;
  peeploc::fw::InjectorConfig config;
  config.mac = peeploc::esp::InjectorMac();  // per board (board_mac.h)
  peeploc::esp::StartWifi(kChannel, WIFI_PROMIS_FILTER_MASK_MGMT, 0, config.mac.octets);
  // The sniffer is built with this address: idf.py -DPEEPLOC_INJECTOR_MAC=...
  const uint8_t* m = config.mac.octets;
  std::printf("peeploc injector: PEEPLOC_INJECTOR_MAC=%02x:%02x:%02x:%02x:%02x:%02x\n", m[0], m[1],
              m[2], m[3], m[4], m[5]);
  config.channel = kChannel;
  static peeploc::fw::Injector injector(config);
  app.firmware = &injector;
  app.lock = xSemaphoreCreateMutex();
  app.hal.SetRxCallback(&peeploc::esp::OnRx<peeploc::fw::Injector>, &app);
  while (true) {
    xSemaphoreTake(app.lock, portMAX_DELAY);
    const int64_t now_ns = static_cast<int64_t>(app.hal.NowNs());
    const int64_t next_ns = injector.Poll(app.hal, now_ns);
    xSemaphoreGive(app.lock);
    // Sleep to the next frame in whole ticks (1 ms at CONFIG_FREERTOS_HZ=1000);
    // shorter waits spin, keeping the 500 us frame spacing.
    const int64_t wait_ms = (next_ns - now_ns) / 1'000'000;
    if (wait_ms > 0) vTaskDelay(pdMS_TO_TICKS(wait_ms));
  }
}
