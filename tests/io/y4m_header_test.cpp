// The y4m stream header: parameters, defaults, errors that name the parameter, formatting.
#include "y4m_testing.h"

namespace doppel::io {
namespace {

using namespace y4m_testing;

// ---------------------------------------------------------------------------- header

TEST(Y4mHeaderTest, ParsesEveryParameter) {
  const Y4mHeader h = parse_y4m_header(
      " W1920 H1080 F30000:1001 It A128:117 C420mpeg2 XYSCSS=420MPEG2 XCOLORRANGE=FULL", "in");
  EXPECT_EQ(h.width, 1920);
  EXPECT_EQ(h.height, 1080);
  EXPECT_EQ(h.fps.num, 30000);
  EXPECT_EQ(h.fps.den, 1001);
  EXPECT_EQ(h.interlace, 't');
  EXPECT_EQ(h.aspect.num, 128);
  EXPECT_EQ(h.aspect.den, 117);
  EXPECT_EQ(h.chroma, Chroma::c420mpeg2);
  EXPECT_FALSE(h.alpha);
  EXPECT_TRUE(h.full_range);
  EXPECT_EQ(h.extensions, (std::vector<std::string>{"YSCSS=420MPEG2", "COLORRANGE=FULL"}));
  EXPECT_EQ(y4m_frame_bytes(h), 3110400u);
}

TEST(Y4mHeaderTest, OptionalParametersHaveDefaults) {
  const Y4mHeader h = parse_y4m_header(" W4 H2", "in");
  EXPECT_EQ(h.chroma, Chroma::c420jpeg);
  EXPECT_FALSE(h.fps.valid());
  EXPECT_FALSE(h.full_range);
  EXPECT_EQ(h.interlace, '?');
  EXPECT_FALSE(parse_y4m_header(" W4 H2 F0:0", "in").fps.valid());
  EXPECT_EQ(parse_y4m_header(" W4 H2 C420", "in").chroma, Chroma::c420jpeg);
  EXPECT_FALSE(parse_y4m_header(" W4 H2 XCOLORRANGE=FULL XCOLORRANGE=LIMITED", "in").full_range);
}

TEST(Y4mHeaderTest, AlphaPlaneCountsInTheFrameSize) {
  const Y4mHeader h = parse_y4m_header(" W4 H2 C444alpha", "in");
  EXPECT_EQ(h.chroma, Chroma::c444);
  EXPECT_TRUE(h.alpha);
  EXPECT_EQ(y4m_frame_bytes(h), 32u);
  EXPECT_EQ(y4m_frame_bytes(parse_y4m_header(" W5 H3 Cmono", "in")), 15u);
  EXPECT_EQ(y4m_frame_bytes(parse_y4m_header(" W5 H3 C422", "in")), 33u);
}

TEST(Y4mHeaderTest, BadParametersAreNamed) {
  const std::pair<std::string, std::string> cases[] = {
      {" H2", "in.y4m: y4m header has no W (width)"},
      {" W4", "in.y4m: y4m header has no H (height)"},
      {" W0 H2", "in.y4m: bad y4m header value \"W0\" (width must be 1..16384)"},
      {" W4 H16385", "in.y4m: bad y4m header value \"H16385\" (height must be 1..16384)"},
      {" W-4 H2", "in.y4m: bad y4m header value \"W-4\" (width must be 1..16384)"},
      {" W4x H2", "in.y4m: bad y4m header value \"W4x\" (width must be 1..16384)"},
      {" W4 H2 F30",
       "in.y4m: bad y4m header value \"F30\" (frame rate must be F<num>:<den>, both positive, or "
       "F0:0)"},
      {" W4 H2 F30:0",
       "in.y4m: bad y4m header value \"F30:0\" (frame rate must be F<num>:<den>, both positive, or "
       "F0:0)"},
      {" W4 H2 Ix",
       "in.y4m: bad y4m header value \"Ix\" (interlacing must be one of Ip It Ib Im I?)"},
      {" W4 H2 A1", "in.y4m: bad y4m header value \"A1\" (pixel aspect must be A<num>:<den>)"},
      {" W4 H2 C420p10",
       "in.y4m: unsupported y4m chroma \"C420p10\": only 8-bit samples are supported"},
      {" W4 H2 Cmono16",
       "in.y4m: unsupported y4m chroma \"Cmono16\": only 8-bit samples are supported"},
      {" W4 H2 C411",
       "in.y4m: unsupported y4m chroma \"C411\" (supported: 420jpeg, 420mpeg2, 420paldv, 420, 422, "
       "444, 444alpha, mono)"},
      {" W4 H2 Q7", "in.y4m: unknown y4m header tag \"Q\" in \"Q7\""},
      {" W4 H2 \x01", "in.y4m: unknown y4m header tag \"\\x01\" in \"\\x01\""},
      {" W16384 H16384 C444",
       "in.y4m: y4m frames of 16384x16384 C444 need 768 MiB, more than the 256 MiB limit"},
  };
  for (const auto& [params, message] : cases) {
    try {
      parse_y4m_header(params, "in.y4m");
      ADD_FAILURE() << "accepted " << params;
    } catch (const InputError& e) {
      EXPECT_EQ(e.what(), message);
    }
  }
}

TEST(Y4mHeaderTest, FormatsWhatItParses) {
  for (std::string params : {" W96 H64 F10:1 Ip A1:1 C420jpeg XYSCSS=420JPEG",
                             " W5 H3 F30000:1001 Ib A0:0 C444alpha", " W8 H8 F0:0 I? A1:1 Cmono"}) {
    EXPECT_EQ(format_y4m_header(parse_y4m_header(params, "in")), "YUV4MPEG2" + params + "\n");
  }
}

TEST(Y4mHeaderTest, ChromaNamesRoundTrip) {
  for (std::string name : {"420jpeg", "420mpeg2", "420paldv", "422", "444", "mono"}) {
    auto c = y4m_chroma_from_name(name);
    ASSERT_TRUE(c) << name;
    EXPECT_EQ(y4m_chroma_name(*c), name);
  }
  EXPECT_FALSE(y4m_chroma_from_name("420"));
  EXPECT_FALSE(y4m_chroma_from_name("444alpha"));
}

TEST(Y4mHeaderTest, QuotesBytesForMessages) {
  EXPECT_EQ(quote_bytes(std::string_view("a\"\\\n\xff", 5)), "\"a\\\"\\\\\\x0a\\xff\"");
  EXPECT_EQ(quote_bytes(std::string(40, 'x')), "\"" + std::string(32, 'x') + "\"...");
}

}  // namespace
}  // namespace doppel::io
