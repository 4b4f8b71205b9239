#include "outputs/journal.h"

#include <sys/stat.h>

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "outputs/fault.h"
#include "outputs/file_io.h"

namespace roasweep {

namespace {

constexpr const char* kMagic = "roasweep-journal";
constexpr const char* kVersion = "1";

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '\\': o += "\\\\"; break;
      case '\t': o += "\\t"; break;
      case '\n': o += "\\n"; break;
      case '\r': o += "\\r"; break;
      case '=': o += "\\e"; break;
      default: o += c;
    }
  }
  return o;
}

bool unescape(std::string_view s, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\') {
      out += s[i];
      continue;
    }
    if (++i >= s.size()) return false;
    switch (s[i]) {
      case '\\': out += '\\'; break;
      case 't': out += '\t'; break;
      case 'n': out += '\n'; break;
      case 'r': out += '\r'; break;
      case 'e': out += '='; break;
      default: return false;
    }
  }
  return true;
}

std::string hexfloat(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

std::string fields(const JournalRecord& r) {
  std::string o;
  for (const auto& [k, v] : r.numbers) o += "\tn:" + escape(k) + "=" + hexfloat(v);
  for (const auto& [k, v] : r.texts) o += "\ts:" + escape(k) + "=" + escape(v);
  return o;
}

std::string line_of(const std::string& payload) {
  char b[16];
  std::snprintf(b, sizeof b, "%08x", static_cast<unsigned>(crc32(payload)));
  return std::string(b) + "\t" + payload + "\n";
}

std::vector<std::string_view> split_tabs(std::string_view s) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = s.find('\t', start);
    parts.push_back(s.substr(start, tab == std::string_view::npos ? std::string_view::npos
                                                                    : tab - start));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  return parts;
}

bool parse_field(std::string_view f, JournalRecord& r) {
  if (f.size() < 3 || f[1] != ':') return false;
  const std::size_t eq = f.find('=');
  if (eq == std::string_view::npos) return false;
  std::string key, val;
  if (!unescape(f.substr(2, eq - 2), key) || key.empty()) return false;
  if (!unescape(f.substr(eq + 1), val)) return false;
  if (f[0] == 'n') {
    if (val.empty()) return false;
    char* end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (*end != '\0') return false;
    r.numbers[key] = v;
  } else if (f[0] == 's') {
    r.texts[key] = val;
  } else {
    return false;
  }
  return true;
}

void sync_fd(int fd, const std::string& path) {
  while (::fdatasync(fd) != 0) {
    if (errno == EINTR) continue;
    throw std::runtime_error(path + ": fdatasync failed: " + std::strerror(errno));
  }
}

}  // namespace

std::uint32_t crc32(std::string_view data) {
  // zlib's crc32 is the CRC-32/ISO-HDLC (IEEE 802.3, reflected polynomial 0xEDB88320) that
  // the journal has always used; it takes the length as uInt, so feed it in chunks.
  uLong c = ::crc32(0L, Z_NULL, 0);
  const auto* p = reinterpret_cast<const Bytef*>(data.data());
  std::size_t left = data.size();
  while (left > 0) {
    const uInt n = static_cast<uInt>(std::min<std::size_t>(left, 1u << 30));
    c = ::crc32(c, p, n);
    p += n;
    left -= n;
  }
  return static_cast<std::uint32_t>(c);
}

double JournalRecord::number(const std::string& key, double fallback) const {
  const auto it = numbers.find(key);
  return it == numbers.end() ? fallback : it->second;
}

std::string JournalRecord::text(const std::string& key) const {
  const auto it = texts.find(key);
  return it == texts.end() ? std::string() : it->second;
}

std::string encode_header(const JournalRecord& header) {
  return line_of(std::string("H\t") + kMagic + "\t" + kVersion + fields(header));
}

std::string encode_point(const JournalPoint& p) {
  return line_of("R\t" + std::to_string(p.index) + fields(p.data));
}

bool decode_line(const std::string& line, bool& is_header, JournalPoint& out) {
  if (line.size() < 11 || line.back() != '\n' || line[8] != '\t') return false;
  const std::string payload = line.substr(9, line.size() - 10);
  const std::string crc_text = line.substr(0, 8);
  char* end = nullptr;
  const unsigned long crc = std::strtoul(crc_text.c_str(), &end, 16);
  if (*end != '\0' || crc != crc32(payload)) return false;
  const auto parts = split_tabs(payload);
  out = JournalPoint{};
  std::size_t first_field = 0;
  if (parts[0] == "H") {
    if (parts.size() < 3 || parts[1] != kMagic || parts[2] != kVersion) return false;
    is_header = true;
    first_field = 3;
  } else if (parts[0] == "R") {
    if (parts.size() < 2 || parts[1].empty()) return false;
    const std::string idx(parts[1]);
    char* e = nullptr;
    const unsigned long long v = std::strtoull(idx.c_str(), &e, 10);
    if (*e != '\0' || idx[0] == '-') return false;
    out.index = static_cast<std::size_t>(v);
    is_header = false;
    first_field = 2;
  } else {
    return false;
  }
  for (std::size_t i = first_field; i < parts.size(); ++i)
    if (!parse_field(parts[i], out.data)) return false;
  return true;
}

JournalContents read_journal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the journal for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  JournalContents c;
  std::map<std::size_t, bool> seen;
  std::size_t start = 0;
  while (start < all.size()) {
    const std::size_t nl = all.find('\n', start);
    const bool complete = nl != std::string::npos;
    const std::string line = all.substr(start, complete ? nl - start + 1 : std::string::npos);
    start = complete ? nl + 1 : all.size();
    bool is_header = false;
    JournalPoint p;
    if (!decode_line(line, is_header, p)) {
      ++c.dropped;
      if (!complete) c.truncated_tail = true;
      continue;
    }
    if (is_header) {
      if (!c.has_header) {
        c.has_header = true;
        c.header = p.data;
      } else {
        ++c.dropped;
      }
      continue;
    }
    if (!c.has_header || seen.count(p.index)) {
      ++c.dropped;
      continue;
    }
    seen[p.index] = true;
    c.points.push_back(std::move(p));
  }
  return c;
}

JournalWriter::JournalWriter(const std::string& path, const JournalRecord& header,
                             const std::vector<JournalPoint>* existing)
    : path_(path) {
  std::string content = encode_header(header);
  if (existing)
    for (const JournalPoint& p : *existing) content += encode_point(p);
  if (existing) {
    // Rewritten atomically (outputs/file_io.h), then reopened for appending.
    write_file_atomically(path, content);
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw std::runtime_error(path + ": cannot open for appending: " + std::strerror(errno));
    return;
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  try {
    write_all(fd_, content, path);
    sync_fd(fd_, path);
    sync_parent_dir(path);
  } catch (...) {
    ::close(fd_);
    ::unlink(path.c_str());
    throw;
  }
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::append(const JournalPoint& p) {
  const std::string line = encode_point(p);
  if (const int err = fault::journal_append_errno(++appends_)) {
    // Injected fault (outputs/fault.h): a partial record, then the error, as a full disk does.
    write_all(fd_, line.substr(0, line.size() / 2), path_);
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(err) + " (injected)");
  }
  write_all(fd_, line, path_);
  sync_fd(fd_, path_);
}

void JournalWriter::check_in_place() const {
  struct stat open_st {}, path_st {};
  if (::fstat(fd_, &open_st) != 0)
    throw std::runtime_error(path_ + ": cannot stat the open journal: " + std::strerror(errno));
  if (::stat(path_.c_str(), &path_st) != 0)
    throw std::runtime_error(path_ + ": the journal is gone (" + std::strerror(errno) +
                             "): the output directory was removed or replaced during the run");
  if (open_st.st_dev != path_st.st_dev || open_st.st_ino != path_st.st_ino || open_st.st_nlink == 0)
    throw std::runtime_error(path_ + ": the journal was replaced or removed during the run");
}

}  // namespace roasweep
