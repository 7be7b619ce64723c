// What the injector and sniffer apps share: the state their Wi-Fi receive
// callback and their main loop both touch, and that callback. The callback
// runs in the Wi-Fi task, the loop in app_main's: the lock serializes them, so
// the firmware object (peeploc::fw::Injector or Sniffer) sees one caller at a
// time.
#pragma once

#include "esp_hal.h"
#include "freertos/FreeRTOS.h"
#include "freertos/semphr.h"

namespace peeploc::esp {

template <typename Firmware>
struct App {
  EspHal hal;
  Firmware* firmware = nullptr;
  SemaphoreHandle_t lock = nullptr;
};

// The receive callback: hands the frame to the app's firmware object.
template <typename Firmware>
void OnRx(void* context, const peeploc::fw::RxFrame& frame) {
  auto* app = static_cast<App<Firmware>*>(context);
  xSemaphoreTake(app->lock, portMAX_DELAY);
  app->firmware->OnFrame(frame);
  xSemaphoreGive(app->lock);
}

}  // namespace peeploc::esp
