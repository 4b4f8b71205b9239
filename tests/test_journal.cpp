// The results journal (outputs/journal.h): exact round trip of numbers and texts, CRC-32
// check value, and detection of truncated and corrupted records; the checked write helper
// behind it and the results file (outputs/file_io.h).
// Sources: CRC-32/ISO-HDLC check value crc32("123456789") = 0xCBF43926 (the standard
// check value of the zlib / IEEE 802.3 CRC); exactness of "%a" round trips (C99 7.19.6.1);
// Linux full(4): every write to /dev/full fails with ENOSPC.
#include "outputs/file_io.h"
#include "outputs/journal.h"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <thread>


namespace roasweep {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Journal, Crc32CheckValue) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);  // CRC-32/ISO-HDLC of no bytes: init 0xFFFFFFFF xor-out 0xFFFFFFFF
}

// Journals of a hand-written table CRC read: these two lines were encoded by one (commit
// ca8fbda); Python's zlib.crc32 gives the same checksums of their payloads (e4279f97,
// cd6c9b4c). Encoding the same records gives the same bytes, and decoding the lines gives
// the records back.
TEST(Journal, LinesOfTheHandWrittenCrcVerify) {
  const std::string table_header =
      "e4279f97\tH\troasweep-journal\t1\tn:points=0x1.9p+7\ts:fingerprint=0123abcd\n";
  const std::string table_point =
      "cd6c9b4c\tR\t17\tn:beta=0x1.a86f0875fcf95p-19\tn:x_H=0x1.31a9fbe76c8b4p-8"
      "\tn:x_L=0x1.76c8b43958106p-9\ts:message=tab\\there\n";
  JournalRecord h;
  h.texts["fingerprint"] = "0123abcd";
  h.numbers["points"] = 200;
  JournalPoint p;
  p.index = 17;
  p.data.numbers["x_L"] = 2.859375e-3;
  p.data.numbers["x_H"] = 4.6640625e-3;
  p.data.numbers["beta"] = 3.1622776601683795e-06;
  p.data.texts["message"] = "tab\there";
  EXPECT_EQ(encode_header(h), table_header);
  EXPECT_EQ(encode_point(p), table_point);
  bool is_header = false;
  JournalPoint q;
  ASSERT_TRUE(decode_line(table_header, is_header, q));
  EXPECT_TRUE(is_header);
  EXPECT_EQ(q.data.text("fingerprint"), "0123abcd");
  ASSERT_TRUE(decode_line(table_point, is_header, q));
  EXPECT_FALSE(is_header);
  EXPECT_EQ(q.index, 17u);
  EXPECT_EQ(q.data.number("x_H", 0), 4.6640625e-3);
  EXPECT_EQ(q.data.text("message"), "tab\there");
}

TEST(Journal, RecordsRoundTripExactly) {
  JournalPoint p;
  p.index = 41;
  const double vals[] = {0.1, -1e-310, 1.0 / 3.0, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN(), 0.0, 6.02214076e23};
  for (int i = 0; i < 7; ++i) p.data.numbers["v" + std::to_string(i)] = vals[i];
  p.data.texts["message"] = "tab\there, newline\nthere, back\\slash, a=b";
  const std::string line = encode_point(p);
  bool is_header = true;
  JournalPoint q;
  ASSERT_TRUE(decode_line(line, is_header, q));
  EXPECT_FALSE(is_header);
  EXPECT_EQ(q.index, 41u);
  for (int i = 0; i < 7; ++i) {
    const double got = q.data.numbers.at("v" + std::to_string(i));
    if (std::isnan(vals[i])) EXPECT_TRUE(std::isnan(got));
    else EXPECT_TRUE(same_bits(got, vals[i])) << i;
  }
  EXPECT_EQ(q.data.texts.at("message"), p.data.texts.at("message"));
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1);  // one record = one line
}

TEST(Journal, CorruptedOrTruncatedLinesAreRejected) {
  JournalPoint p;
  p.index = 3;
  p.data.numbers["x_L"] = 1.5e-3;
  const std::string line = encode_point(p);
  bool h = false;
  JournalPoint q;
  std::string flipped = line;
  flipped[line.size() / 2] ^= 0x01;  // one bit
  EXPECT_FALSE(decode_line(flipped, h, q));
  EXPECT_FALSE(decode_line(line.substr(0, line.size() - 1), h, q));  // no LF
  EXPECT_FALSE(decode_line(line.substr(0, line.size() / 2), h, q));
}

TEST(Journal, ReaderKeepsValidRecordsAndFlagsATruncatedTail) {
  const std::string path = ::testing::TempDir() + "/journal-test-" + std::to_string(::getpid());
  std::filesystem::remove(path);
  JournalRecord header;
  header.texts["fingerprint"] = "abc";
  {
    JournalWriter w(path, header);
    for (std::size_t i = 0; i < 3; ++i) {
      JournalPoint p;
      p.index = i;
      p.data.numbers["x"] = static_cast<double>(i) * 0.5;
      w.append(p);
    }
  }
  // Append half a record, as a crash in the middle of a write would leave.
  JournalPoint p;
  p.index = 7;
  p.data.numbers["x"] = 9;
  const std::string half = encode_point(p).substr(0, 12);
  { std::ofstream(path, std::ios::app | std::ios::binary) << half; }
  JournalContents c = read_journal(path);
  EXPECT_TRUE(c.has_header);
  EXPECT_EQ(c.header.text("fingerprint"), "abc");
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[2].data.number("x", -1), 1.0);
  EXPECT_EQ(c.dropped, 1u);
  EXPECT_TRUE(c.truncated_tail);
  // Resuming rewrites the journal without the broken tail.
  { JournalWriter w(path, header, &c.points); }
  c = read_journal(path);
  EXPECT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.dropped, 0u);
  std::filesystem::remove(path);
}

// write_all delivers every byte, in order, through a pipe whose reader takes its time: 1 MiB
// is 16 times the default pipe buffer (pipe(7)), so the writer blocks and resumes.
TEST(FileIo, WriteAllDeliversEveryByteThroughAPipe) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::string data(1 << 20, '\0');
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 131 % 251);
  std::string got;
  std::thread reader([&] {
    char buf[4096];
    ssize_t n;
    while ((n = ::read(fds[0], buf, sizeof buf)) > 0) got.append(buf, static_cast<std::size_t>(n));
  });
  write_all(fds[1], data, "pipe");
  ::close(fds[1]);
  reader.join();
  ::close(fds[0]);
  EXPECT_EQ(got.size(), data.size());
  EXPECT_TRUE(got == data);
}

// A failing write is an exception naming the path and the system's reason.
TEST(FileIo, WriteAllNamesThePathAndTheError) {
  const int fd = ::open("/dev/full", O_WRONLY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  try {
    write_all(fd, "abc", "/some/out.h5");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), std::string("/some/out.h5: write failed: ") + std::strerror(ENOSPC));
  }
  ::close(fd);
  EXPECT_THROW(write_all(-1, "abc", "bad-fd"), std::runtime_error);  // EBADF
  write_all(-1, "", "bad-fd");  // nothing to write: no system call, no error
}

}  // namespace
}  // namespace roasweep
