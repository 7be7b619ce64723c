// Serial capture with a report of how it ended (docs/reliability.md).
// SerialOptions, OpenSerial and the plain CaptureSerial are in decoder.h; this
// overload also says why the capture stopped, so that a device that goes away
// mid-capture (USB unplugged, board reset, pty master closed) is reported by
// name while every record already received is kept.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "peeploc/core/status.h"
#include "peeploc/firmware_host/decoder.h"

namespace peeploc::fwhost {

enum class CaptureEndReason : uint8_t {
  kDuration = 0,  // duration_s elapsed
  kIdle = 1,      // idle_timeout_s without a byte
  kStopped = 2,   // *stop was set
  kDeviceLost = 3,  // the device hung up or a read/poll failed (see `detail`)
};

struct CaptureEnd {
  CaptureEndReason reason = CaptureEndReason::kStopped;
  std::string detail;        // kDeviceLost: "hung up" or the failing call and errno text
  double elapsed_s = 0.0;    // from open to the end of the capture
  uint64_t bytes = 0;        // bytes read from the device
  // Set when the raw log could not be written (disk full, ...): the capture
  // went on and kept every record in memory, but the log is incomplete.
  std::string raw_log_error;
};

// As CaptureSerial in decoder.h. Errors only before the first byte (the device
// or the raw log cannot be opened, bad baud rate); after that the capture
// always returns what it decoded, and `end` says why it stopped. The raw log
// is written with write(2) as bytes arrive (no user-space buffering), so a
// SIGKILL loses none of the bytes already read: re-ingesting the log
// (`peeploc ingest --replay`) recovers every record received.
Result<DecodedStream> CaptureSerial(const SerialOptions& options, const std::atomic<bool>* stop,
                                    CaptureEnd* end);

// One line for the user, e.g. "serial device hung up after 1.52 s (15750
// bytes read)"; empty unless end.reason is kDeviceLost.
std::string DescribeDeviceLoss(const CaptureEnd& end);

}  // namespace peeploc::fwhost
