#include "sweeps/run/run_journal.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ostream>

#include "engine/error.h"
#include "sweeps/run/run_files.h"

namespace roasweep {

namespace {

JournalState resume_state(const std::string& out, const JournalRecord& header, std::size_t n,
                          bool dry_run, std::ostream& log) {
  const std::string jpath = journal_path(out);
  JournalState st;
  st.results.resize(n);
  if (!file_exists(jpath)) {
    if (file_exists(out)) {
      log << "roasweep: nothing to resume: " << out << " is complete (no journal " << jpath << ")\n";
      st.complete = true;
      return st;
    }
    throw InputError("--resume: no journal " + jpath + " to resume (run without --resume)");
  }
  JournalContents jc;
  try {
    jc = read_journal(jpath);
  } catch (const std::exception& e) {
    throw InputError(std::string("--resume: ") + e.what());
  }
  // A kill between creating the journal and completing its header line leaves a journal
  // with no complete record at all: nothing was finished, so the run starts over.
  const bool nothing_recorded =
      !jc.has_header && jc.points.empty() && jc.dropped <= 1 && (jc.dropped == 0 || jc.truncated_tail);
  if (!jc.has_header && !nothing_recorded)
    throw InputError("--resume: " + jpath + " has no valid header; use --force to start over");
  if (nothing_recorded) {
    log << "roasweep: " << jpath << " holds no complete record (interrupted as it was "
        << "created); starting the run from the beginning\n";
    if (!dry_run && ::unlink(jpath.c_str()) != 0)
      throw InputError("cannot remove the empty journal " + jpath + ": " + std::strerror(errno));
    st.resuming = true;
    return st;
  }
  if (jc.header.text("fingerprint") != header.text("fingerprint") ||
      jc.header.number("points", -1) != static_cast<double>(n))
    throw InputError("--resume: " + jpath + " was written for a different config or program (" +
                     jc.header.text("config_path") + ", roasweep " + jc.header.text("program_version") +
                     "); use --force to start over");
  for (JournalPoint& p : jc.points) {
    if (p.index >= n) continue;
    st.results[p.index] = p.data;
    st.kept.push_back(std::move(p));
  }
  if (jc.dropped)
    log << "roasweep: " << jpath << ": " << jc.dropped << " incomplete or corrupt record"
        << (jc.dropped == 1 ? "" : "s") << (jc.truncated_tail ? " (truncated last record)" : "")
        << " dropped; those points are redone\n";
  st.resuming = true;
  return st;
}

}  // namespace

JournalState prepare_journal(const std::string& out, const std::string& from, const JournalRecord& header,
                             std::size_t n, bool resume, bool force, bool dry_run, std::ostream& log) {
  if (resume && !force) return resume_state(out, header, n, dry_run, log);
  const std::string jpath = journal_path(out);
  if (file_exists(out) && !force) throw InputError(from + "output " + out + " exists; use --force to overwrite it");
  if (file_exists(jpath) && !force)
    throw InputError(from + "output " + out + ": the journal " + jpath +
                     " of an interrupted run exists; use --resume to complete it or --force to start over");
  if (file_exists(jpath) && !dry_run && ::unlink(jpath.c_str()) != 0)
    throw InputError("cannot remove the old journal " + jpath + ": " + std::strerror(errno));
  JournalState st;
  st.results.resize(n);
  return st;
}

}  // namespace roasweep
