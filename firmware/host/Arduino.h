// Host stand-in: the subset of the Arduino core API that firmware/moladis uses, with the
// ArduinoCore-API signatures. Declarations only (see README.md).
#pragma once

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef uint8_t pin_size_t;
typedef enum { LOW = 0, HIGH = 1, CHANGE = 2, FALLING = 3, RISING = 4 } PinStatus;
typedef enum { INPUT = 0x0, OUTPUT = 0x1, INPUT_PULLUP = 0x2, INPUT_PULLDOWN = 0x3 } PinMode;

void pinMode(pin_size_t pinNumber, PinMode pinMode);
void digitalWrite(pin_size_t pinNumber, PinStatus status);
PinStatus digitalRead(pin_size_t pinNumber);
int analogRead(pin_size_t pinNumber);
void analogReadResolution(int bits);
enum analogReferenceMode { AR_VDD, AR_INTERNAL, AR_INTERNAL1V2, AR_INTERNAL2V4 };  // pins_arduino.h (Nano 33 BLE)
void analogReference(uint8_t mode);
unsigned long millis(void);
unsigned long micros(void);
void delay(unsigned long ms);
void delayMicroseconds(unsigned int us);

// Nano 33 BLE pin numbers (variant pins_arduino.h).
static const pin_size_t D2 = 2;
static const pin_size_t D4 = 4;
static const pin_size_t D5 = 5;
static const pin_size_t A0 = 14;
static const pin_size_t A7 = 21;
static const pin_size_t LED_BUILTIN = 13;

class String {
 public:
  String(const char* cstr = "");
  const char* c_str() const;
  unsigned int length() const;
  char charAt(unsigned int index) const;

 private:
  char _buffer[48] = {};  // the real String is on the heap; the host fake keeps it inline
};

class Print {
 public:
  virtual ~Print() = default;
  virtual size_t write(uint8_t c) = 0;
  size_t print(const char* s);
  size_t print(char c);
  size_t print(int n, int base = 10);
  size_t print(unsigned int n, int base = 10);
  size_t print(long n, int base = 10);
  size_t print(unsigned long n, int base = 10);
  size_t print(double n, int digits = 2);
  size_t println(const char* s);
  size_t println(int n, int base = 10);
  size_t println(unsigned int n, int base = 10);
  size_t println(double n, int digits = 2);
  size_t println(void);
};

class Stream : public Print {};

class HardwareSerial : public Stream {
 public:
  void begin(unsigned long baud);
  size_t write(uint8_t c) override;
  int available(void);
  int read(void);
  explicit operator bool();
};

extern HardwareSerial Serial;
