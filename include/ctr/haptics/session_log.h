#pragma once
// Append-only session log of the haptic loop: every tick's device state, buttons, set-point,
// forces, mode and IK output. What headless replay reads.
//
// File format (little-endian, version kLogVersion):
//   header : "CTRHLOG1" | u32 version | u32 record_bytes | f64 start_unix_s | u32 text_len |
//            text[text_len] (free text: device, config, realtime grant) | u32 CRC-32C of it all
//   blocks : u32 magic 'BLK1' | u16 type | u16 reserved | u32 index | u32 count | u32 bytes |
//            payload[bytes] | u32 CRC-32C over the block header and payload
//            type 1: `count` records of record_bytes each; type 2: summary text (key = value)
// Blocks are written whole (one write() each) by a thread of their own, so a crash loses at most
// the block being written; a reader stops at the first truncated or corrupt block and says so.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ctr/core/device_sample.h"
#include "ctr/haptics/channels.h"

namespace ctr::haptics {

constexpr std::uint32_t kLogVersion = 1;

/// The container under every version of the log (header + typed, checksummed blocks), for
/// formats built on it (session logs v2, include/ctr/session/session_log.h).
struct LogContainer {
  std::uint32_t version = kLogVersion;
  std::uint32_t record_bytes = 0;  ///< 0: the v1 LogRecord's size
  double start_unix_s = -1;        ///< < 0: now (CLOCK_REALTIME); deterministic logs give 0
};
/// Block types of the container (v1 uses 1 and 2; v2 adds 3).
enum LogBlockType : std::uint16_t {
  kLogBlockRecords = 1,
  kLogBlockSummary = 2,
  kLogBlockEvents = 3
};

/// One tick, as logged. Plain and fixed-size (it crosses the spsc queue out of the loop).
struct LogRecord {
  std::uint64_t tick = 0;
  double t_s = 0;                     ///< loop time since start [s]
  double latency_s = 0;               ///< wake-up latency of this tick [s]
  core::DeviceSample device;          ///< the device state as received (p_D, v_D, ...)
  std::uint32_t mode = 0;             ///< SetPointMode bits
  std::uint32_t fault = 0;            ///< DeviceFault
  Vec3 p_W{};                         ///< set-point [m]
  Vec3 f_D{}, f_gvf_D{}, f_frvf_D{};  ///< forces [N]
  double d_path = -1, d_wall = -1;    ///< [m]
  // IK output seen this tick
  std::uint64_t ik_seq = 0;
  Vec3 ik_tip_W{};
  std::int32_t ik_n_q = 0;
  std::array<double, kMaxJoints> ik_q{};
  double ik_cost = 0, ik_d_col = 0, ik_d_sta = 0;
};
/// Bytes of one serialised record.
std::size_t logRecordBytes();

/// Writes the haptics log (format v1: `ctrguide haptics`'s records) or, through the second
/// constructor, another format's blocks in the same container (session::SessionLogWriter's v2).
class HapticsLogWriter {
 public:
  /// Creates the file (throws std::runtime_error naming it). records_per_block: 100 = 0.1 s.
  HapticsLogWriter(const std::string& path, const std::string& header_text,
                   std::uint32_t records_per_block = 100);
  /// A writer of another format on the same container: blocks come only through writeBlock().
  HapticsLogWriter(const std::string& path, const std::string& header_text,
                   const LogContainer& container);
  ~HapticsLogWriter();
  /// Buffers a record; writes a block when full.
  void append(const LogRecord& r);
  /// Writes the partial block now.
  void flush();
  /// Writes a summary block (key = value text).
  /// A failed write (disk full, file-size limit) throws std::runtime_error naming the file and
  /// the reason, after cutting the torn block: the file stays valid up to its last complete
  /// block and is closed; later appends throw again, writeSummary() and close() do nothing.
  void writeSummary(const std::string& text);
  /// Writes one block of the given type holding `count` items in payload[0, n) (after the
  /// buffered v1 records, if any). Throws as writeSummary().
  void writeBlock(std::uint16_t type, std::uint32_t count, const std::uint8_t* payload,
                  std::size_t n);
  void close();
  std::uint64_t records() const { return records_; }
  std::uint64_t blocks() const { return index_; }

 private:
  void writeHeader(const std::string& header_text, const LogContainer& container);
  void writeBuffered(std::uint16_t type, std::uint32_t count, std::size_t n);
  std::string path_;
  std::string what_;  ///< "session log <path>", built once: writing a block allocates nothing
  int fd_ = -1;
  std::uint32_t per_block_;
  std::vector<std::uint8_t> buf_;
  std::uint32_t in_buf_ = 0, index_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t good_end_ = 0;  ///< file offset after the last complete block
  std::string failure_;         ///< why writing stopped (the file is closed then)
};

/// What a log holds.
struct LogInfo {
  std::uint32_t version = 0;
  std::uint32_t record_bytes = 0;
  double start_unix_s = 0;
  std::string header_text;
  std::uint64_t blocks = 0, records = 0;
  double first_t_s = 0, last_t_s = 0;
  std::string summary;     ///< the last summary block
  bool clean_end = true;   ///< false: a truncated or corrupt block ends it
  std::string end_detail;  ///< what ended it
};

/// Reads a log block by block (throws std::runtime_error on a bad header).
class SessionLogReader {
 public:
  explicit SessionLogReader(const std::string& path);
  /// Reads any container version in [1, max_version] block by block (nextBlock(); next() then
  /// returns nothing). For formats built on the container.
  SessionLogReader(const std::string& path, std::uint32_t max_version);
  /// The next block of any type; false at the end or at a bad block (info() says which).
  /// payload stays valid until the next call.
  bool nextBlock(std::uint16_t& type, std::uint32_t& count, const std::uint8_t*& payload,
                 std::uint32_t& bytes);
  ~SessionLogReader();
  /// The next record; false at the end (or at a bad block: see info()).
  bool next(LogRecord& r);
  /// Reads to the end and returns the totals.
  LogInfo readAll();
  const LogInfo& info() const { return info_; }

 private:
  bool loadBlock();
  bool readBlock(std::uint16_t& type, std::uint32_t& count, std::uint32_t& bytes);
  void open();
  void readHeader();  // the constructor's checks (it closes the file when they throw)
  std::FILE* f_ = nullptr;
  std::string path_;
  LogInfo info_;
  std::vector<std::uint8_t> block_;
  std::uint32_t block_count_ = 0, block_pos_ = 0;
  std::uint32_t max_version_ = kLogVersion;
  bool raw_ = false;
  std::uint64_t file_size_ = 0, pos_ = 0;  ///< every size read is checked against these
};

/// Writes the records of a log as CSV (one row per tick, SI units); returns the row count.
std::uint64_t exportCsv(const std::string& log_path, const std::string& csv_path);

}  // namespace ctr::haptics
