// Injected output faults, for tests of the failure paths that a test cannot always produce
// for real (a full disk needs a small file system, a read-only directory does not stop root).
//
//   ROASWEEP_FAULT=journal_append:K:ERRNO   the K-th journal append of this process (K >= 1)
//                                            writes half of its record, then fails with ERRNO
//   ROASWEEP_FAULT=results_write:ERRNO       the results file fails after its temporary file
//                                            was written, before the rename
// ERRNO is ENOSPC, EROFS, EIO or EACCES. Unset (the normal case) nothing is injected; the
// variable is read once. The failure then takes exactly the path a real one takes: the
// same write(2) error handling, message (with "(injected)" appended) and clean-up.
#pragma once
#include <string>

namespace roasweep::fault {

// For the journal: 0 when the append numbered `count` (1-based) must not fail, else the
// errno to fail with.
int journal_append_errno(long count);
// For the results file: 0 or the errno to fail with.
int results_write_errno();

}  // namespace roasweep::fault
