// Pure protocol code on byte fixtures (the fixtures were computed independently of this code).
#include <gtest/gtest.h>

#include "drivers/serial/dac_protocol.h"
#include "drivers/serial/line_framer.h"
#include "drivers/serial/optotune_protocol.h"
#include "tests/support/test_support.h"

namespace umbra::drivers {
namespace {

using umbra::testing::Bytes;

TEST(LineFramer, SplitsLinesAcrossFeedsAndBoundsGarbage) {
  LineFramer f(8);
  f.Feed("OK\r\nPO");
  EXPECT_EQ(*f.Next(), "OK");
  EXPECT_FALSE(f.Next().has_value());
  f.Feed("S 1 2\n");
  EXPECT_EQ(*f.Next(), "POS 1 2");
  f.Feed("0123456789abc");
  auto garbage = f.Next();
  ASSERT_TRUE(garbage.has_value());
  EXPECT_TRUE(f.overflow());
}

TEST(DacProtocol, EncodesCommandsToTheDocumentedBytes) {
  dac::Command move;
  move.op = dac::Op::kMove;
  move.target = {1.5, -2.25};
  EXPECT_EQ(dac::EncodeCommand(move, false), "MOVE 1.500000 -2.250000\n");
  EXPECT_EQ(dac::EncodeCommand(move, true), "MOVE 1.500000 -2.250000*3D\n");
  dac::Command pos;
  pos.op = dac::Op::kPosition;
  EXPECT_EQ(dac::EncodeCommand(pos, false), "POS?\n");
  dac::Command mark;
  mark.op = dac::Op::kMark;
  mark.channel = 2;
  EXPECT_EQ(dac::EncodeCommand(mark, false), "MARK 2\n");
}

TEST(DacProtocol, ParsesRepliesAndRejectsGarbage) {
  auto pos = dac::ParseReply("POS 1.500000 -2.250000*60", dac::Op::kPosition, true);
  ASSERT_TRUE(pos.ok()) << pos.status().ToString();
  EXPECT_DOUBLE_EQ(pos->position.x_deg, 1.5);
  EXPECT_DOUBLE_EQ(pos->position.y_deg, -2.25);
  auto lim = dac::ParseReply("LIM -20 20 -15 15", dac::Op::kLimits, false);
  ASSERT_TRUE(lim.ok());
  EXPECT_DOUBLE_EQ(lim->limits.y_max_deg, 15);
  auto id = dac::ParseReply("ID umbra,udac-2,0042,1.3", dac::Op::kId, false);
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(id->id, "umbra,udac-2,0042,1.3");
  auto err = dac::ParseReply("ERR 3 target out of range", dac::Op::kMove, false);
  ASSERT_TRUE(err.ok());
  EXPECT_EQ(err->kind, dac::Reply::Kind::kError);
  EXPECT_EQ(err->error_code, 3);
  EXPECT_EQ(err->error_message, "target out of range");

  EXPECT_EQ(dac::ParseReply("POS 1.5", dac::Op::kPosition, false).status().code(), StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("POS 1.5 x", dac::Op::kPosition, false).status().code(),
            StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("OK", dac::Op::kPosition, false).status().code(), StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("POS 1.500000 -2.250000*61", dac::Op::kPosition, true).status().code(),
            StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("POS 1 2", dac::Op::kPosition, true).status().code(), StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("SETTLED 2", dac::Op::kSettled, false).status().code(), StatusCode::kFormatError);
  EXPECT_EQ(dac::ParseReply("LIM 5 -5 0 1", dac::Op::kLimits, false).status().code(),
            StatusCode::kFormatError);
}

TEST(DacProtocol, DeviceSideRoundTrips) {
  auto move = dac::ParseCommand("MOVE 0.25 -3");
  ASSERT_TRUE(move.ok());
  EXPECT_EQ(move->op, dac::Op::kMove);
  EXPECT_DOUBLE_EQ(move->target.y_deg, -3.0);
  EXPECT_EQ(dac::ParseCommand("JUMP 1 2").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(dac::ParseCommand("MARK 9").status().code(), StatusCode::kInvalidArgument);
  dac::Reply settled;
  settled.kind = dac::Reply::Kind::kSettled;
  settled.settled = true;
  EXPECT_EQ(dac::EncodeReply(settled, false), "SETTLED 1\n");
}

TEST(OptotuneProtocol, Crc16IsCrc16Arc) { EXPECT_EQ(optotune::Crc16("123456789"), 0xBB3D); }

TEST(OptotuneProtocol, BinaryFramesMatchFixtures) {
  optotune::Request get{optotune::CommandId::kGetValue, 0, optotune::Register::kPosition, 0.0f};
  EXPECT_EQ(optotune::EncodeRequest(get), Bytes({0x11, 0x00, 0x01, 0x01}));
  EXPECT_EQ(optotune::EncodeFrame(optotune::EncodeRequest(get)),
            Bytes({0x7e, 0x11, 0x00, 0x01, 0x01, 0xc5, 0x6c, 0x7d}));
  optotune::Request set{optotune::CommandId::kSetValue, 1, optotune::Register::kStaticInput, 0.5f};
  EXPECT_EQ(optotune::EncodeFrame(optotune::EncodeRequest(set)),
            Bytes({0x7e, 0x10, 0x01, 0x00, 0x01, 0x00, 0x00, 0x00, 0x3f, 0x6c, 0x1c, 0x7d}));
  // Escaping: SOF, EOF and ESC inside the payload.
  EXPECT_EQ(optotune::EncodeFrame(Bytes({0x01, 0x7e, 0x7d, 0x7c})),
            Bytes({0x7e, 0x01, 0x7c, 0x5e, 0x7c, 0x5d, 0x7c, 0x5c, 0x41, 0x55, 0x7d}));
}

TEST(OptotuneProtocol, DecoderYieldsPayloadsSkipsNoiseAndRejectsBadCrc) {
  optotune::FrameDecoder d;
  // Noise, an escaped frame split over two feeds, a frame with a bad CRC, a value response.
  d.Feed(Bytes({0x00, 0x55, 0x7e, 0x01, 0x7c, 0x5e, 0x7c}));
  auto none = d.Next();
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  d.Feed(Bytes({0x5d, 0x7c, 0x5c, 0x41, 0x55, 0x7d, 0x7e, 0x11, 0x00, 0x01, 0x01, 0xc5, 0x6d, 0x7d}));
  d.Feed(Bytes({0x7e, 0x91, 0x00, 0x00, 0x00, 0x80, 0xbe, 0xfd, 0x31, 0x7d}));
  auto first = d.Next();
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(**first, Bytes({0x01, 0x7e, 0x7d, 0x7c}));
  EXPECT_EQ(d.skipped_bytes(), 2u);
  auto bad = d.Next();
  EXPECT_EQ(bad.status().code(), StatusCode::kFormatError);
  EXPECT_NE(bad.status().message().find("CRC"), std::string::npos);
  auto value = d.Next();
  ASSERT_TRUE(value.ok() && value->has_value());
  optotune::Request get{optotune::CommandId::kGetValue, 0, optotune::Register::kPosition, 0.0f};
  auto response = optotune::DecodeResponse(**value, get);
  ASSERT_TRUE(response.ok());
  EXPECT_FLOAT_EQ(response->value, -0.25f);
  // A response to another command is refused.
  optotune::Request status{optotune::CommandId::kStatus};
  EXPECT_EQ(optotune::DecodeResponse(**value, status).status().code(), StatusCode::kFormatError);
  // Dangling escape.
  d.Feed(Bytes({0x7e, 0x01, 0x02, 0x7c, 0x7d}));
  EXPECT_NE(d.Next().status().message().find("dangling escape"), std::string::npos);
}

TEST(OptotuneProtocol, DeviceSideDecodesWhatTheHostEncodes) {
  optotune::Request set{optotune::CommandId::kSetValue, 1, optotune::Register::kStaticInput, -0.75f};
  auto back = optotune::DecodeRequest(optotune::EncodeRequest(set));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->channel, 1);
  EXPECT_FLOAT_EQ(back->value, -0.75f);
  EXPECT_EQ(optotune::DecodeRequest(Bytes({0x11, 0x00, 0x99, 0x09})).status().code(),
            StatusCode::kFormatError);
  optotune::Response fw{optotune::CommandId::kFirmwareId, 0, "MRE2-1.4.2"};
  EXPECT_EQ(optotune::EncodeResponse(fw), Bytes({0x81, 0x00}) + "MRE2-1.4.2");
}

TEST(OptotuneProtocol, SimpleModeLines) {
  optotune::Request set{optotune::CommandId::kSetValue, 0, optotune::Register::kStaticInput, 0.125f};
  EXPECT_EQ(optotune::EncodeTextRequest(set), "SETVALUE 0 0x0100 0.125\r\n");
  optotune::Request get{optotune::CommandId::kGetValue, 1, optotune::Register::kPosition, 0.0f};
  EXPECT_EQ(optotune::EncodeTextRequest(get), "GETVALUE 1 0x0101\r\n");
  auto value = optotune::ParseTextResponse("VALUE -0.5", get);
  ASSERT_TRUE(value.ok());
  EXPECT_FLOAT_EQ(value->value, -0.5f);
  optotune::Request status{optotune::CommandId::kStatus};
  auto st = optotune::ParseTextResponse("STATUS 0x00000001", status);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->status, optotune::kStatusSettled);
  auto err = optotune::ParseTextResponse("ERROR 7", set);
  ASSERT_TRUE(err.ok());
  EXPECT_EQ(err->error, 7);
  EXPECT_EQ(optotune::ParseTextResponse("VALUE nope", get).status().code(), StatusCode::kFormatError);
  EXPECT_EQ(optotune::ParseTextResponse("OK", get).status().code(), StatusCode::kFormatError);
  auto req = optotune::ParseTextRequest("SETVALUE 0 0x0100 0.125");
  ASSERT_TRUE(req.ok());
  EXPECT_FLOAT_EQ(req->value, 0.125f);
  EXPECT_FALSE(optotune::ParseTextRequest("SETVALUE 0 0x0999 1").ok());
}

}  // namespace
}  // namespace umbra::drivers
