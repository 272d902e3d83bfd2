// Byte-level fixtures for the SCIP 2.0 codec and reply parser.
#include "drivers/hokuyo/scip.hpp"

#include <gtest/gtest.h>

#include "drivers/hokuyo/scip_emulator.hpp"

using namespace att::drivers::hokuyo;

TEST(Scip, ChecksumExamplesFromTheSpec) {
  EXPECT_EQ(scip_checksum("00"), 'P');
  EXPECT_EQ(scip_checksum("99"), 'b');
}

TEST(Scip, EncodingExamplesFromTheSpec) {
  EXPECT_EQ(scip_encode(1234, 2), "CB");
  EXPECT_EQ(scip_encode(5432, 3), "1Dh");
  EXPECT_EQ(scip_encode(16000000, 4), "m2@0");
  EXPECT_EQ(*scip_decode("CB"), 1234u);
  EXPECT_EQ(*scip_decode("1Dh"), 5432u);
  EXPECT_EQ(*scip_decode("m2@0"), 16000000u);
  EXPECT_FALSE(scip_decode("1D~").has_value());
}

TEST(Scip, ParserSplitsPipelinedRepliesAndAcceptsCrlf) {
  ScipReplyParser p;
  std::vector<ScipReply> out;
  p.feed("BM\n00P\n\nQT\r\n00", out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].echo(), "BM");
  p.feed("P\r\n\r\n", out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].lines[1], "00P");
}

TEST(Scip, ParserDropsAnOverlongGarbageLineAndResyncs) {
  ScipReplyParser p(32);
  std::vector<ScipReply> out;
  p.feed(std::string(100, 'x') + "\nmore\n\nBM\n00P\n\n", out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].echo(), "BM");
  EXPECT_EQ(p.dropped_lines(), 1u);
}

TEST(Scip, ParserDropsALineWithBytesNoScipReplyHasAndResyncs) {
  // random bytes with newlines (a babbling sensor): short lines, but with control and
  // 8-bit bytes that SCIP never sends; the reply they are in is dropped, not delivered
  ScipReplyParser p;
  std::vector<ScipReply> out;
  p.feed(std::string("MD0000\n99b\nab\x01") + "cd\n\xff\xfe\n\nBM\n00P\n\n", out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].echo(), "BM");
  EXPECT_EQ(p.dropped_lines(), 2u);  // both garbage lines
  // printable text and CRLF stay accepted
  p.feed("QT\r\n00P ~;:\r\n\r\n", out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].lines[1], "00P ~;:");
  EXPECT_EQ(p.dropped_lines(), 2u);
  // every byte value at every position of a 20-byte line: dropped exactly when SCIP
  // never sends it (the check looks at 8 bytes at a time)
  for (int b = 0; b < 256; ++b) {
    if (b == '\n') continue;
    for (int at = 0; at < 20; ++at) {
      ScipReplyParser q;
      std::vector<ScipReply> got;
      std::string line(20, 'A');
      line[static_cast<std::size_t>(at)] = static_cast<char>(b);
      q.feed("BM\n" + line + "\n\n", got);
      const bool scip = (b >= 0x20 && b <= 0x7E) || b == '\r';
      ASSERT_EQ(q.dropped_lines(), scip ? 0u : 1u) << "byte " << b << " at " << at;
      ASSERT_EQ(got.size(), scip ? 1u : 0u) << "byte " << b << " at " << at;
    }
  }
}

TEST(Scip, RecycledRepliesComeBackWholeAndUnmixed) {
  // Replies handed back with recycle() lend their buffers to the next ones: what comes
  // out must be exactly what came in, with no line left over from the earlier reply.
  ScipReplyParser p;
  std::vector<ScipReply> out;
  p.feed("MD0000\n99b\nlong line one of the first reply\nanother\n\n", out);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_EQ(out[0].lines.size(), 4u);
  p.recycle(out);
  EXPECT_TRUE(out.empty());
  p.feed("BM\n00P\n\nQT\n00P\n\n", out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].lines, (std::vector<std::string>{"BM", "00P"}));
  EXPECT_EQ(out[1].lines, (std::vector<std::string>{"QT", "00P"}));
  p.recycle(out);
  p.feed("VV\n00P\nMODL:x;y\n\n", out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].lines, (std::vector<std::string>{"VV", "00P", "MODL:x;y"}));
}

TEST(Scip, ScanRequestRoundTrip) {
  const std::string c = scan_command('E', 0, 1080, 1, 0, 0, true);
  EXPECT_EQ(c, "ME0000108001000");
  auto r = parse_scan_request(c);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->steps(), 1081);
  EXPECT_TRUE(r->streamed);
  EXPECT_FALSE(parse_scan_request("MD1000000001000"));  // end < start
  EXPECT_FALSE(parse_scan_request("MDxx"));
}

// A hand-built MD reply whose 3-char values straddle the 64-char line breaks.
static ScipReply make_md_reply(int steps, std::uint32_t base) {
  std::string data;
  for (int i = 0; i < steps; ++i) data += scip_encode(base + static_cast<std::uint32_t>(i), 3);
  ScipReply r;
  r.lines.push_back(scan_command('D', 0, steps - 1, 1, 0, 0, true));
  r.lines.push_back("99b");
  r.lines.push_back(scip_line(scip_encode(4242, 4)));
  for (std::size_t i = 0; i < data.size(); i += 64) r.lines.push_back(scip_line(data.substr(i, 64)));
  return r;
}

TEST(Scip, DecodesValuesAcrossLineBreaks) {
  ScipReply r = make_md_reply(50, 1000);  // 150 chars: values straddle at 64 and 128
  ScipScan s;
  ASSERT_EQ(decode_scan(r, s), ScipError::kNone);
  EXPECT_EQ(s.timestamp_ms, 4242u);
  ASSERT_EQ(s.ranges_mm.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(s.ranges_mm[static_cast<std::size_t>(i)], 1000u + static_cast<unsigned>(i));
}

TEST(Scip, DetectsChecksumGarbageTruncationAndStatus) {
  ScipScan s;
  ScipReply bad_sum = make_md_reply(50, 1000);
  bad_sum.lines[3].back() = bad_sum.lines[3].back() == '0' ? '1' : '0';
  EXPECT_EQ(decode_scan(bad_sum, s), ScipError::kBadDataSum);

  ScipReply garbage = make_md_reply(50, 1000);
  garbage.lines[4][5] = '~';
  EXPECT_EQ(decode_scan(garbage, s), ScipError::kBadChar);

  ScipReply truncated = make_md_reply(50, 1000);
  truncated.lines.pop_back();
  EXPECT_EQ(decode_scan(truncated, s), ScipError::kLength);

  ScipReply status = make_md_reply(50, 1000);
  status.lines[1] = scip_line("50");
  EXPECT_EQ(decode_scan(status, s), ScipError::kStatus);

  ScipReply bad_status_sum = make_md_reply(50, 1000);
  bad_status_sum.lines[1] = "99c";
  EXPECT_EQ(decode_scan(bad_status_sum, s), ScipError::kBadStatusSum);

  ScipReply too_short;
  too_short.lines = {"MD0000004901000", "99b"};
  EXPECT_EQ(decode_scan(too_short, s), ScipError::kTooShort);
}

TEST(Scip, InfoLinesWithEitherChecksumConvention) {
  ScipReply r;
  r.lines = {"PP", "00P"};
  const std::string a = "DMIN:23";
  r.lines.push_back(a + ";" + scip_checksum(a));  // sum without ';'
  const std::string b = "DMAX:60000;";
  r.lines.push_back(b + scip_checksum(b));  // sum including ';'
  r.lines.push_back("ARES:1440;x");          // bad sum
  // a line whose checksum char happens to be ';' (0x3B is in the alphabet)
  std::string c = "TIME:";
  for (char x = '0'; x <= 'o'; ++x) {
    if (scip_checksum("TIME:" + std::string(1, x) + "000") == ';') {
      c += std::string(1, x) + "000";
      break;
    }
  }
  ASSERT_EQ(scip_checksum(c), ';');
  r.lines.push_back(c + ";;");
  int bad = 0;
  auto m = parse_info(r, &bad);
  EXPECT_EQ(m.at("DMIN"), "23");
  EXPECT_EQ(m.at("DMAX"), "60000");
  EXPECT_EQ(m.count("ARES"), 0u);
  EXPECT_EQ(m.at("TIME").size(), 4u);
  EXPECT_EQ(bad, 1);
}

TEST(Scip, StepAnglesOfTheUtm30lx) {
  SensorParams p{"UTM-30LX", 23, 60000, 1440, 0, 1080, 540, 2400};
  EXPECT_NEAR(p.step_angle_rad(540), 0.0, 1e-12);
  EXPECT_NEAR(p.step_angle_rad(0), -135.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(p.step_angle_rad(1080), 135.0 * M_PI / 180.0, 1e-9);
}

TEST(Scip, TimestampsUnwrapAt24Bits) {
  TimestampUnwrapper u;
  EXPECT_EQ(u.unwrap(0xFFFFF0), 0xFFFFF0);
  EXPECT_EQ(u.unwrap(0x000010), 0x1000010);
  EXPECT_EQ(u.unwrap(0x000020), 0x1000020);
}

TEST(ScipEmulator, AnswersTheHandshakeAndStreams) {
  ScipEmulator emu(emulator_model("utm30lx"), [](std::uint64_t, double, auto& r, auto& in) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      r[i] = 1000 + static_cast<std::uint32_t>(i);
      in[i] = 500;
    }
  });
  ScipReplyParser parser;
  std::vector<ScipReply> out;
  parser.feed(emu.on_bytes("PP\nXX\nME0000108001000\n", 0.0), out);
  ASSERT_EQ(out.size(), 3u);
  auto pp = parse_params(parse_info(out[0]));
  ASSERT_TRUE(pp);
  EXPECT_EQ(pp->amax, 1080);
  EXPECT_EQ(scip_status(out[1])->code, "0E");  // unknown command
  EXPECT_EQ(scip_status(out[2])->code, "00");  // ME acknowledged
  EXPECT_TRUE(emu.on_bytes("", 0.0).empty());
  EXPECT_TRUE(emu.tick(0.0).empty());  // not due yet
  parser.feed(emu.tick(0.03), out);
  ASSERT_EQ(out.size(), 4u);
  ScipScan s;
  ASSERT_EQ(decode_scan(out[3], s), ScipError::kNone);
  ASSERT_EQ(s.ranges_mm.size(), 1081u);
  EXPECT_EQ(s.ranges_mm[1080], 2080u);
  EXPECT_EQ(s.intensities[7], 500u);
}

TEST(ScipParams, AValueTooLongForAnIntIsRejectedNotOverflowed) {
  // found by fuzz_scip (UBSan: signed overflow in parse_params on a garbage PP reply)
  std::map<std::string, std::string> pp = {{"DMIN", "23"},   {"DMAX", "60000"}, {"ARES", "1440"}, {"AMIN", "0"},
                                           {"AMAX", "1080"}, {"AFRT", "540"},   {"SCAN", "2400"}};
  ASSERT_TRUE(parse_params(pp));
  pp["ARES"] = "99999999999999999999";
  EXPECT_FALSE(parse_params(pp));
}

TEST(ScipEmulator, ParameterErrorsAndFaultSpec) {
  ScipEmulator emu(emulator_model("urg04lx"), [](std::uint64_t, double, auto&, auto&) {});
  ScipReplyParser parser;
  std::vector<ScipReply> out;
  parser.feed(emu.on_bytes("MD0044900001000\nGD0044072501\n", 0.0), out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(scip_status(out[0])->code, "04");  // end step beyond AMAX
  EXPECT_EQ(scip_status(out[1])->code, "02");  // GD needs BM first
  auto f = parse_faults("garble=0.5,drop-after=10,seed=7");
  EXPECT_DOUBLE_EQ(f.garble_probability, 0.5);
  EXPECT_EQ(f.drop_after_scans, 10);
  EXPECT_THROW(parse_faults("bogus=1"), std::invalid_argument);
  EXPECT_THROW(parse_faults("garble"), std::invalid_argument);
}
