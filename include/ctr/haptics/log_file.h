#pragma once
// The log file: the crash-safe block container every CTRGuide log uses, with its records (one
// per 1 kHz tick, haptics/log_record.h). `ctrguide haptics` writes it with records only; the
// session log (session/session_log.h) adds its header conventions and event blocks.
//
// File format (little-endian):
//   header : "CTRHLOG1" | u32 version | u32 record_bytes | f64 start_unix_s | u32 text_len |
//            text[text_len] (free text: "key = value" lines) | u32 CRC-32C of it all
//   blocks : u32 magic 'BLK1' | u16 type | u16 reserved | u32 index | u32 count | u32 bytes |
//            payload[bytes] | u32 CRC-32C over the block header and payload
//            type 1: `count` records of record_bytes each; type 2: summary text (key = value);
//            type 3: session events (session/session_log.h)
// version 2 (written): records are LogRecords. version 1 (read only, the haptics log until
// 2026-12-25): records of 392 bytes in v1's layout (src/haptics/log_v1.cpp), converted on read.
// Blocks are written whole (one write() each) by a thread of their own, so a crash loses at most
// the block being written; a reader stops at the first truncated or damaged block and says so,
// keeping what came before.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ctr/haptics/log_record.h"

namespace ctr::haptics {

/// The version this program writes (and the newest it reads; it reads 1 as well).
constexpr std::uint32_t kLogVersion = kLogRecordVersion;

/// The header's "format = ..." value of a haptics log (`ctrguide haptics`: records only, no
/// session), followed by the version.
inline constexpr const char* kHapticsLogFormat = "ctrguide haptics log";
/// Block types of the container.
enum LogBlockType : std::uint16_t {
  kLogBlockRecords = 1,
  kLogBlockSummary = 2,
  kLogBlockEvents = 3
};

/// Writes a log: records buffered into blocks of records_per_block, or (the session log) blocks
/// it assembles itself through writeBlock(). One writer thread.
class LogWriter {
 public:
  /// Creates the file (throws std::runtime_error naming it). records_per_block: 100 = 0.1 s;
  /// 0: a blocks-only writer (append() refused, no record buffer: the session log assembles
  /// its blocks itself). start_unix_s < 0: now (CLOCK_REALTIME); deterministic logs give 0.
  LogWriter(const std::string& path, const std::string& header_text,
            std::uint32_t records_per_block = 100, double start_unix_s = -1);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;
  /// Buffers a record; writes a block when full. Allocates nothing.
  void append(const LogRecord& r);
  /// Writes the partial block now.
  void flush();
  /// Writes a summary block (key = value text).
  /// A failed write (disk full, file-size limit) throws std::runtime_error naming the file and
  /// the reason, after cutting the torn block: the file stays valid up to its last complete
  /// block and is closed; later appends throw again, writeSummary() and close() do nothing.
  void writeSummary(const std::string& text);
  /// Writes one block of the given type holding `count` items in payload[0, n) (after the
  /// buffered records, if any). Throws as writeSummary().
  void writeBlock(std::uint16_t type, std::uint32_t count, const std::uint8_t* payload,
                  std::size_t n);
  void close();
  std::uint64_t records() const { return records_; }
  std::uint64_t blocks() const { return index_; }

 private:
  void writeHeader(const std::string& header_text, double start_unix_s);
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

/// Reads a log of version 1 or 2 (throws std::runtime_error with a one-line reason on a bad
/// header). Either record by record (next()) or block by block (nextBlock(), record()): not both.
class LogReader {
 public:
  explicit LogReader(const std::string& path);
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;
  /// The next block of any type; false at the end or at a bad block (info() says which). A
  /// records block whose size is not count * record_bytes is such a bad block. payload stays
  /// valid until the next call.
  bool nextBlock(std::uint16_t& type, std::uint32_t& count, const std::uint8_t*& payload,
                 std::uint32_t& bytes);
  /// Record i of a records block's payload, converted from the file's version.
  void record(const std::uint8_t* payload, std::uint32_t i, LogRecord& r) const;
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
  std::uint64_t file_size_ = 0, pos_ = 0;  ///< every size read is checked against these
};

/// Writes the records of a log (either version) as CSV in the columns of today's record (one
/// row per tick, SI units); returns the row count.
std::uint64_t exportCsv(const std::string& log_path, const std::string& csv_path);

}  // namespace ctr::haptics
