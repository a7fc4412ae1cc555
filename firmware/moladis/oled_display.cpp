#include "oled_display.h"

#include <stdio.h>

#include "moladis/core/device.h"

namespace moladis {

void OledDisplay::begin(uint8_t address) {
  oled_.begin(&Adafruit128x32, address);
  oled_.setFont(Adafruit5x7);
  oled_.clear();
}

void OledDisplay::lines(const char* top, const char* bottom, bool big_bottom) {
  oled_.clear();
  oled_.set1X();
  oled_.setCursor(0, 0);
  oled_.print(top);
  if (big_bottom) oled_.set2X();
  oled_.setCursor(0, 2);
  oled_.print(bottom);
  oled_.set1X();
}

void OledDisplay::show(const core::ScreenInfo& info) {
  char line[24];
  using core::Screen;
  switch (info.screen) {
    case Screen::Idle:
      snprintf(line, sizeof line, "%u held", static_cast<unsigned>(info.captures_held));
      lines("MOLADIS", line, false);
      break;
    case Screen::Stabilising:
      snprintf(line, sizeof line, "%u s", static_cast<unsigned>(info.seconds_left));
      lines("- Estabilizacion -", line, true);
      break;
    case Screen::Capturing:
      lines("Capturando", "movimiento", false);
      break;
    case Screen::Processing:
      lines("Calculando velocidad", "y posiciones", false);
      break;
    case Screen::Ready:
    case Screen::Acknowledged:
      if (info.peak_speed_cmps == core::kNoPeak) {
        snprintf(line, sizeof line, "-- m/s");
      } else {
        snprintf(line, sizeof line, "%u.%02u m/s", info.peak_speed_cmps / 100u,
                 info.peak_speed_cmps % 100u);
      }
      lines(info.screen == Screen::Ready
                ? (info.connected ? "Conectado" : "Esperando Bluetooth")
                : "Transmision finalizada",
            line, true);
      break;
    case Screen::Transferring:
      snprintf(line, sizeof line, "%u %%", static_cast<unsigned>(info.percent));
      lines("- Enviando datos -", line, true);
      break;
    case Screen::Busy:
      lines("Memoria llena:", "enviar capturas", false);
      break;
    case Screen::VaultFull:
      // Continuous mode: every region of the session vault holds an unsynced throw, so the
      // next one would not be kept. Nothing held is overwritten.
      snprintf(line, sizeof line, "%u lanzam.", static_cast<unsigned>(info.captures_held));
      lines("Memoria llena: sync", line, false);
      break;
  }
}

}  // namespace moladis
