#include "outputs/fault.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace roasweep::fault {

namespace {

struct Spec {
  long append_at = 0;    // 0: none
  int append_errno = 0;
  int results_errno = 0;
};

int parse_errno(const std::string& s) {
  if (s == "ENOSPC") return ENOSPC;
  if (s == "EROFS") return EROFS;
  if (s == "EIO") return EIO;
  if (s == "EACCES") return EACCES;
  return 0;
}

Spec read_spec() {
  Spec s;
  const char* env = std::getenv("ROASWEEP_FAULT");
  if (!env || !*env) return s;
  const std::string v = env;
  if (v.rfind("journal_append:", 0) == 0) {
    const std::string rest = v.substr(15);
    const auto colon = rest.find(':');
    if (colon == std::string::npos) return s;
    char* end = nullptr;
    const long k = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + colon || k < 1) return s;
    s.append_at = k;
    s.append_errno = parse_errno(rest.substr(colon + 1));
    if (!s.append_errno) s.append_at = 0;
  } else if (v.rfind("results_write:", 0) == 0) {
    s.results_errno = parse_errno(v.substr(14));
  }
  return s;
}

const Spec& spec() {
  static const Spec s = read_spec();
  return s;
}

}  // namespace

int journal_append_errno(long count) {
  return spec().append_at != 0 && count == spec().append_at ? spec().append_errno : 0;
}

int results_write_errno() { return spec().results_errno; }

}  // namespace roasweep::fault
