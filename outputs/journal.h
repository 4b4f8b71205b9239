// The results journal: an append-only text file beside the output (OUT.h5.journal) that
// makes every finished sweep point durable the moment it finishes, so `kill -9` loses only
// the points in flight and `roasweep run --resume` completes only the missing ones.
//
// Format (one record per line, UTF-8, fields separated by TAB):
//   <crc32 as 8 hex digits> TAB <payload> LF
// The CRC-32 (IEEE 802.3, as zlib's crc32) covers the payload bytes. The first record is
// the header, payload  "H" TAB "roasweep-journal" TAB <version> TAB <fields...>; each
// further record is a point, payload  "R" TAB <index> TAB <fields...>. A field is
// "n:KEY=VALUE" with VALUE a C99 hexadecimal float ("%a", exact round trip; nan, inf) or
// "s:KEY=TEXT" with backslash escapes for backslash, TAB, LF and CR in KEY and TEXT.
//
// Every append is followed by fdatasync. Reading accepts every record whose line is
// complete and whose checksum matches; anything else (a truncated last line after a
// crash, a corrupted line) is dropped and counted, and the point is redone on resume.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "outputs/file_io.h"  // sync_parent_dir, for the journal's callers

namespace roasweep {

std::uint32_t crc32(std::string_view data);

// A flat record of named numbers and texts (keys unique, order kept).
struct JournalRecord {
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> texts;
  double number(const std::string& key, double fallback) const;
  std::string text(const std::string& key) const;  // "" if absent
};

struct JournalPoint {
  std::size_t index = 0;
  JournalRecord data;
};

// Encoding of one line (with its trailing LF), and its inverse; decode returns false when
// the line is incomplete, malformed or fails its checksum.
std::string encode_header(const JournalRecord& header);
std::string encode_point(const JournalPoint& p);
bool decode_line(const std::string& line, bool& is_header, JournalPoint& out);

struct JournalContents {
  bool has_header = false;
  JournalRecord header;
  std::vector<JournalPoint> points;  // valid point records, first occurrence of each index
  std::size_t dropped = 0;           // incomplete or corrupt lines skipped
  bool truncated_tail = false;       // the file did not end with a complete record
};
// Throws std::runtime_error if the file cannot be read.
JournalContents read_journal(const std::string& path);

// Appends durable records. Not thread-safe: callers serialise appends.
class JournalWriter {
 public:
  // Creates `path` (must not exist) holding the header, or with `existing` — a journal
  // being resumed — rewrites it atomically as header + existing points (dropping corrupt
  // lines), then opens it for appending. Throws std::runtime_error naming the path.
  JournalWriter(const std::string& path, const JournalRecord& header,
                const std::vector<JournalPoint>* existing = nullptr);
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  void append(const JournalPoint& p);  // write + fdatasync; throws on failure
  // Throws std::runtime_error if `path` no longer names the file being appended to (the
  // directory was removed, renamed or replaced): appends would then go to a file nobody
  // can find.
  void check_in_place() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  long appends_ = 0;
};

}  // namespace roasweep
