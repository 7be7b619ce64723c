// The record codec: CRC and COBS reference vectors, the record's golden wire
// bytes (shared by encoder and decoder), round trips, and every corruption kind
// costing only the damaged records.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "peeploc/firmware/cobs.h"
#include "peeploc/firmware/crc32.h"
#include "peeploc/firmware/record.h"

namespace peeploc::fw {
namespace {

TEST(Crc32, CheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
  EXPECT_EQ(Crc32(nullptr, 0), 0u);
  // Continuation equals one pass.
  const uint32_t first = Crc32(reinterpret_cast<const uint8_t*>(s), 4);
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(s) + 4, 5, first), 0xCBF43926u);
}

std::vector<uint8_t> Encode(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(CobsMaxEncodedSize(in.size()));
  const size_t n = CobsEncode(in.data(), in.size(), out.data(), out.size());
  out.resize(n);
  return out;
}

TEST(Cobs, ReferenceVectors) {
  // The examples of Cheshire and Baker (1999) / the COBS Wikipedia page.
  EXPECT_EQ(Encode({0x00}), (std::vector<uint8_t>{0x01, 0x01}));
  EXPECT_EQ(Encode({0x00, 0x00}), (std::vector<uint8_t>{0x01, 0x01, 0x01}));
  EXPECT_EQ(Encode({0x11, 0x22, 0x00, 0x33}), (std::vector<uint8_t>{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(Encode({0x11, 0x22, 0x33, 0x44}), (std::vector<uint8_t>{0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(Encode({0x11, 0x00, 0x00, 0x00}), (std::vector<uint8_t>{0x02, 0x11, 0x01, 0x01, 0x01}));
  std::vector<uint8_t> run(254);
  for (size_t i = 0; i < run.size(); ++i) run[i] = static_cast<uint8_t>(i + 1);
  const auto e = Encode(run);
  ASSERT_EQ(e.size(), 256u);
  EXPECT_EQ(e[0], 0xFF);
  EXPECT_EQ(e[255], 0x01);
}

TEST(Cobs, RoundTripAndRejection) {
  for (size_t n = 0; n < 600; n += 37) {
    std::vector<uint8_t> in(n);
    for (size_t i = 0; i < n; ++i) in[i] = static_cast<uint8_t>((i * 7) % 5 == 0 ? 0 : i);
    const auto e = Encode(in);
    for (uint8_t b : e) ASSERT_NE(b, 0);
    std::vector<uint8_t> out(n + 1);
    ASSERT_EQ(CobsDecode(e.data(), e.size(), out.data(), out.size()), static_cast<long>(n));
    out.resize(n);
    EXPECT_EQ(out, in);
  }
  const uint8_t zero_inside[] = {0x03, 0x11, 0x00};
  uint8_t out[8];
  EXPECT_EQ(CobsDecode(zero_inside, 3, out, 8), -1);
  const uint8_t past_end[] = {0x05, 0x11};
  EXPECT_EQ(CobsDecode(past_end, 2, out, 8), -1);
  uint8_t small[2];
  EXPECT_EQ(CobsEncode(zero_inside, 3, small, 2), 0u);
}

Record Golden() {
  Record r;
  r.flags = kRecordFlagRetry;
  r.frame_seq = 0x0abc;
  r.record_seq = 0x01020304;
  r.time_ns = 0x1122334455667788ull;
  r.ap = {{0x02, 0x00, 0x00, 0x00, 0x00, 0x07}};
  r.rtt_cycles = 10000;
  r.rssi_dbm = -45;
  r.channel = 6;
  return r;
}

// Payload 01 01 bc0a 04030201 8877665544332211 020000000007 10270000 d3 06,
// CRC32 (zlib) = 0x1eb55934 appended little-endian, COBS-stuffed by hand:
// 17 bytes before the first zero (code 0x12), four zeros (0x12, 01, 01, 01 ...).
const std::vector<uint8_t> kGoldenFrame = {
    0x00, 0x12, 0x01, 0x01, 0xbc, 0x0a, 0x04, 0x03, 0x02, 0x01, 0x88, 0x77,
    0x66, 0x55, 0x44, 0x33, 0x22, 0x11, 0x02, 0x01, 0x01, 0x01, 0x04, 0x07,
    0x10, 0x27, 0x01, 0x07, 0xd3, 0x06, 0x34, 0x59, 0xb5, 0x1e, 0x00};

TEST(RecordCodec, GoldenWireBytes) {
  uint8_t buf[64];
  const size_t n = EncodeRecordFrame(Golden(), buf, sizeof buf);
  ASSERT_EQ(n, kRecordFrameLen);
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + n), kGoldenFrame);
  EXPECT_EQ(EncodeRecordFrame(Golden(), buf, kRecordFrameLen - 1), 0u);
}

TEST(RecordCodec, DecoderReadsTheGoldenBytes) {
  StreamDecoder d;
  Record r;
  int records = 0;
  for (uint8_t b : kGoldenFrame) {
    if (d.Push(b, &r) == DecodeEvent::kRecord) {
      ++records;
      EXPECT_EQ(r, Golden());
    }
  }
  EXPECT_EQ(records, 1);
  EXPECT_EQ(d.stats().corrupt, 0u);
  EXPECT_EQ(d.stats().bytes, kRecordFrameLen);
}

TEST(RecordCodec, UnknownVersionIsSkippedAndCounted) {
  uint8_t raw[kRecordPayloadLen + 4];
  PackRecord(Golden(), raw);
  raw[0] = 2;
  const uint32_t crc = Crc32(raw, kRecordPayloadLen);
  for (int i = 0; i < 4; ++i) raw[kRecordPayloadLen + i] = static_cast<uint8_t>(crc >> (8 * i));
  uint8_t frame[40] = {0};
  const size_t n = CobsEncode(raw, sizeof raw, frame + 1, sizeof frame - 2);
  frame[n + 1] = 0;
  StreamDecoder d;
  Record r;
  for (size_t i = 0; i < n + 2; ++i) EXPECT_NE(d.Push(frame[i], &r), DecodeEvent::kRecord);
  EXPECT_EQ(d.stats().bad_version, 1u);
  EXPECT_EQ(d.stats().records, 0u);
}

TEST(RecordCodec, DebugLineRoundTripAndExactText) {
  char line[kMaxDebugLineLen];
  const size_t n = FormatDebugLine(Golden(), line, sizeof line);
  ASSERT_GT(n, 0u);
  EXPECT_EQ(std::string(line, n),
            "#PL1 seq=16909060 fseq=2748 t=1234605616436508552 ap=02:00:00:00:00:07 "
            "cyc=10000 rssi=-45 ch=6 fl=1\n");
  Record r;
  ASSERT_TRUE(ParseDebugLine(line, n, &r));
  EXPECT_EQ(r, Golden());
  EXPECT_FALSE(ParseDebugLine(line, n - 3, &r));  // "fl=" without a value
  std::string bad(line, n);
  bad.replace(bad.find("rssi=-45"), 8, "rssi=-300");
  EXPECT_FALSE(ParseDebugLine(bad.data(), bad.size(), &r));
  Record extreme = Golden();
  extreme.rssi_dbm = -128;
  extreme.time_ns = ~uint64_t{0};
  extreme.rtt_cycles = 0xFFFFFFFFu;
  const size_t m = FormatDebugLine(extreme, line, sizeof line);
  ASSERT_TRUE(ParseDebugLine(line, m, &r));
  EXPECT_EQ(r, extreme);
  EXPECT_EQ(FormatDebugLine(Golden(), line, 20), 0u);
}

// ---- corruption: each kind costs only the damaged records ----------------

Record Numbered(uint32_t i) {
  Record r = Golden();
  r.record_seq = i;
  r.rtt_cycles = 9000 + i;
  r.time_ns = 1'000'000ull * i;
  r.ap.octets[5] = static_cast<uint8_t>(i);
  r.flags = 0;
  return r;
}

std::vector<uint8_t> Stream(uint32_t n) {
  std::vector<uint8_t> s;
  uint8_t buf[kRecordFrameLen];
  for (uint32_t i = 0; i < n; ++i) {
    const size_t k = EncodeRecordFrame(Numbered(i), buf, sizeof buf);
    s.insert(s.end(), buf, buf + k);
  }
  return s;
}

std::vector<uint32_t> DecodeAll(const std::vector<uint8_t>& s, DecoderStats* stats = nullptr) {
  StreamDecoder d;
  Record r;
  std::vector<uint32_t> seqs;
  for (uint8_t b : s) {
    if (d.Push(b, &r) == DecodeEvent::kRecord) {
      EXPECT_EQ(r, Numbered(r.record_seq));
      seqs.push_back(r.record_seq);
    }
  }
  d.Finish();
  if (stats != nullptr) *stats = d.stats();
  return seqs;
}

std::vector<uint32_t> AllBut(uint32_t n, std::vector<uint32_t> lost) {
  std::vector<uint32_t> v;
  for (uint32_t i = 0; i < n; ++i) {
    bool skip = false;
    for (uint32_t l : lost) skip = skip || l == i;
    if (!skip) v.push_back(i);
  }
  return v;
}

TEST(RecordCodec, EveryBitFlipCostsAtMostTheRecordItHits) {
  constexpr uint32_t kN = 5;
  const auto clean = Stream(kN);
  for (size_t byte = 0; byte < clean.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      auto s = clean;
      s[byte] = static_cast<uint8_t>(s[byte] ^ (1u << bit));
      const uint32_t hit = static_cast<uint32_t>(byte / kRecordFrameLen);
      // Even a flipped delimiter costs only its own record: the neighbour's
      // delimiter still ends (or starts) the neighbour.
      DecoderStats st;
      EXPECT_EQ(DecodeAll(s, &st), AllBut(kN, {hit})) << byte << ":" << bit;
      // One damaged chunk, or two when the flip made a 0x00 that split it.
      EXPECT_GE(st.corrupt, 1u) << byte << ":" << bit;
      EXPECT_LE(st.corrupt, 2u) << byte << ":" << bit;
    }
  }
}

TEST(RecordCodec, TruncationGarbageAndPartialTail) {
  constexpr uint32_t kN = 6;
  const auto clean = Stream(kN);
  // Record 2 truncated to 20 bytes (its tail and its closing delimiter lost).
  std::vector<uint8_t> s = clean;
  s.erase(s.begin() + 2 * kRecordFrameLen + 20, s.begin() + 3 * kRecordFrameLen);
  EXPECT_EQ(DecodeAll(s), AllBut(kN, {2}));

  // Garbage (with and without zeros, and a fake debug tag) between records 3 and 4.
  s = clean;
  const std::vector<uint8_t> garbage = {'#', 'P', 'L', '1', ' ', 0x7f, 0x00, 0x12, 0x01,
                                        0xff, 0x00, 0x00, 0x55, 0x33};
  s.insert(s.begin() + 4 * kRecordFrameLen, garbage.begin(), garbage.end());
  DecoderStats st;
  EXPECT_EQ(DecodeAll(s, &st), AllBut(kN, {}));
  EXPECT_GE(st.corrupt, 2u);

  // 10 KB of garbage without a zero: the oversize chunk is dropped, nothing after it.
  s = clean;
  s.insert(s.begin() + 1 * kRecordFrameLen, 10'000, 0x5a);
  EXPECT_EQ(DecodeAll(s, &st), AllBut(kN, {}));
  EXPECT_EQ(st.oversize, 1u);

  // A partial frame at the end: only the last record is lost, and it is counted.
  s.assign(clean.begin(), clean.end() - 7);
  EXPECT_EQ(DecodeAll(s, &st), AllBut(kN, {kN - 1}));
  EXPECT_EQ(st.truncated_tail, 1u);

  // Records and debug lines interleave.
  s = Stream(2);
  char line[kMaxDebugLineLen];
  const size_t n = FormatDebugLine(Numbered(7), line, sizeof line);
  s.push_back(0);
  s.insert(s.end(), line, line + n);
  s.push_back(0);
  StreamDecoder d;
  Record r;
  int lines = 0;
  for (uint8_t b : s)
    if (d.Push(b, &r) == DecodeEvent::kDebugLine) {
      ++lines;
      EXPECT_EQ(r, Numbered(7));
    }
  EXPECT_EQ(lines, 1);
  EXPECT_EQ(d.stats().records, 2u);
}

}  // namespace
}  // namespace peeploc::fw
