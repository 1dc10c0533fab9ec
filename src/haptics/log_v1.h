#pragma once
// Version 1 of the log record (`ctrguide haptics` until 2026-12-25), read for compatibility
// only: nothing writes it any more. Internal to ctr_haptics (the container's reader).

#include <cstddef>
#include <cstdint>

#include "ctr/haptics/log_record.h"

namespace ctr::haptics::v1 {

/// Bytes of one v1 record (392).
std::size_t recordBytes();
/// Reads recordBytes() bytes at in into the record of today's format: fields v1 had are set
/// (its `mode` is haptic_mode, `ik_n_q` is n_q), the rest stay at their defaults, ik_seq is
/// dropped (log_record.h says why).
void decodeRecord(const std::uint8_t* in, LogRecord& r);

}  // namespace ctr::haptics::v1
