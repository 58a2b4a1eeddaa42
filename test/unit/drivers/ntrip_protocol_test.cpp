// NTRIP request building and reply parsing, without sockets.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gici/ntrip/protocol.hpp"

namespace gici::ntrip {
namespace {

class Collect final : public PayloadSink {
 public:
  void on_payload(std::span<const std::uint8_t> bytes) override {
    data.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  std::string data;
};

std::span<const std::uint8_t> as_bytes(std::string_view text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

// Feeds `text` whole, then one byte at a time, and checks both give the same result.
struct Parsed {
  Status status;
  Reply reply = Reply::kPending;
  std::string payload;
  ParserStats stats;
};

Parsed parse(std::string_view text, bool bytewise) {
  ResponseParser parser;
  Collect sink;
  Status status;
  if (bytewise) {
    for (std::size_t i = 0; i < text.size(); ++i) {
      const Status fed = parser.feed(as_bytes(text.substr(i, 1)), sink);
      if (status.ok())
        status = fed;  // the first error
    }
  } else {
    status = parser.feed(as_bytes(text), sink);
  }
  return {status, parser.reply(), sink.data, parser.stats()};
}

TEST(NtripBase64, MatchesTheRfc4648TestVectors) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  // RFC 7617's example credentials.
  EXPECT_EQ(base64_encode("Aladdin:open sesame"), "QWxhZGRpbjpvcGVuIHNlc2FtZQ==");
}

TEST(NtripRequest, Version2HasHostVersionAuthorisationAndGgaHeaders) {
  Request r;
  r.host = "caster.example";
  r.port = 2102;
  r.mountpoint = "VRS3";
  r.user = "Aladdin";
  r.password = "open sesame";
  r.gga = "$GPGGA,120000.00,3540.0000,N,13940.0000,E,1,10,1.0,50.0,M,40.0,M,,*6A";
  auto text = build_request(r);
  ASSERT_TRUE(text.ok()) << text.error().message();
  EXPECT_EQ(text.value(),
            "GET /VRS3 HTTP/1.1\r\n"
            "Host: caster.example:2102\r\n"
            "Ntrip-Version: Ntrip/2.0\r\n"
            "User-Agent: NTRIP gici-fw/0.1\r\n"
            "Authorization: Basic QWxhZGRpbjpvcGVuIHNlc2FtZQ==\r\n"
            "Ntrip-GGA: " +
                r.gga +
                "\r\n"
                "Connection: close\r\n"
                "\r\n");
}

TEST(NtripRequest, Version1SendsTheGgaLineAfterTheHeader) {
  Request r;
  r.host = "10.0.0.1";
  r.mountpoint = "RTCM3";
  r.version = Version::kV1;
  r.gga = "$GPGGA,x*00";
  auto text = build_request(r);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text.value(),
            "GET /RTCM3 HTTP/1.0\r\nUser-Agent: NTRIP gici-fw/0.1\r\n\r\n$GPGGA,x*00\r\n");
}

TEST(NtripRequest, RejectsMissingFieldsAndHeaderInjection) {
  Request r;
  r.host = "h";
  EXPECT_EQ(build_request(r).error().code(), Errc::kInvalidArgument);  // no mountpoint
  r.mountpoint = "M";
  r.user = "u\r\nX-Evil: 1";
  auto text = build_request(r);
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().message().find("line break"), std::string_view::npos);
  r.user = "u";
  r.mountpoint = "A B";
  EXPECT_FALSE(build_request(r).ok());
}

TEST(NtripParser, Version1IcyReplyStreamsEverythingAfterTheStatusLine) {
  // Binary data right after the status line, holding CR LF pairs of its own.
  std::string reply = "ICY 200 OK\r\n";
  std::string data("\xD3\x00\x13\r\n\r\n\x3E\xD0\x00\x03\x8A\x00", 14);
  for (bool bytewise : {false, true}) {
    Parsed p = parse(reply + data, bytewise);
    ASSERT_TRUE(p.status.ok()) << p.status.error().message();
    EXPECT_EQ(p.reply, Reply::kStream);
    EXPECT_EQ(p.payload, data);
    EXPECT_EQ(p.stats.header_bytes, reply.size());
  }
}

TEST(NtripParser, Version2ChunkedReplyIsDechunkedWhateverTheFeedSize) {
  const std::string reply =
      "HTTP/1.1 200 OK\r\n"
      "Ntrip-Version: Ntrip/2.0\r\n"
      "Content-Type: gnss/data\r\n"
      "transfer-encoding:  Chunked\r\n"
      "\r\n"
      "5\r\nHELLO\r\n"
      "1A;name=value\r\nabcdefghijklmnopqrstuvwxyz\r\n"
      "3\r\n\r\n\r\r\n"
      "0\r\n"
      "Trailer: x\r\n"
      "\r\n";
  for (bool bytewise : {false, true}) {
    ResponseParser parser;
    Collect sink;
    Status status;
    if (bytewise) {
      for (char c : reply)
        status = parser.feed(as_bytes(std::string_view(&c, 1)), sink);
    } else {
      status = parser.feed(as_bytes(reply), sink);
    }
    ASSERT_TRUE(status.ok()) << status.error().message();
    EXPECT_EQ(parser.reply(), Reply::kStream);
    EXPECT_TRUE(parser.chunked());
    EXPECT_TRUE(parser.finished());
    EXPECT_EQ(sink.data, std::string("HELLOabcdefghijklmnopqrstuvwxyz\r\n\r", 34));
    EXPECT_EQ(parser.stats().chunks, 3u);
    EXPECT_EQ(parser.stats().payload_bytes + parser.stats().header_bytes, reply.size());
  }
}

TEST(NtripParser, Version2IdentityBodyIsPayload) {
  Parsed p = parse("HTTP/1.1 200 OK\r\nContent-Type: gnss/data\r\n\r\nDATA", false);
  ASSERT_TRUE(p.status.ok());
  EXPECT_EQ(p.payload, "DATA");
}

TEST(NtripParser, SourceTableListsItsMountpointsAndIsNotPayload) {
  const std::string table =
      "SOURCETABLE 200 OK\r\n"
      "Server: caster\r\n"
      "Content-Type: text/plain\r\n"
      "\r\n"
      "CAS;caster.example;2101;Example;none;0;JPN;35.0;139.0;0.0.0.0;0;http://x\r\n"
      "STR;KAMAKURA;Kamakura;RTCM 3.2;1005(10),1077(1);2;GPS+GAL;SNIP;JPN;35.3;139.5;0;0;"
      "gici;none;B;N;5000;\r\n"
      "STR;NYA1;Ny-Alesund;RTCM 3.3;1077(1);2;GPS;SNIP;NOR;78.9;11.9;0;0;x;none;B;N;1;\r\n"
      "ENDSOURCETABLE\r\n";
  for (bool bytewise : {false, true}) {
    ResponseParser parser;
    Collect sink;
    for (std::size_t i = 0; i < table.size(); i += bytewise ? 1 : table.size())
      ASSERT_TRUE(
          parser
              .feed(as_bytes(std::string_view(table).substr(i, bytewise ? 1 : table.size())), sink)
              .ok());
    EXPECT_EQ(parser.reply(), Reply::kSourceTable);
    EXPECT_TRUE(parser.finished());
    EXPECT_TRUE(sink.data.empty());
    EXPECT_EQ(parser.stats().source_table_entries, 2u);
    EXPECT_EQ(parser.source_table_mounts(), "KAMAKURA, NYA1");
  }
  // NTRIP 2 announces a table by its content type.
  Parsed p = parse("HTTP/1.1 200 OK\r\nContent-Type: gnss/sourcetable\r\n\r\nSTR;A;\r\n", false);
  EXPECT_EQ(p.reply, Reply::kSourceTable);
  EXPECT_TRUE(p.payload.empty());
}

TEST(NtripParser, RefusalsAreClassified) {
  EXPECT_EQ(parse("HTTP/1.0 401 Unauthorized\r\n\r\n", false).reply, Reply::kUnauthorized);
  EXPECT_EQ(parse("HTTP/1.1 404 Not Found\r\n\r\n", false).reply, Reply::kNotFound);
  Parsed p = parse("HTTP/1.1 503 Service Unavailable\r\nRetry-After: 5\r\n\r\nbusy", false);
  EXPECT_EQ(p.reply, Reply::kOtherStatus);
  EXPECT_TRUE(p.payload.empty());  // an error page is not data
}

TEST(NtripParser, MalformedRepliesGiveErrorsWithTheOffset) {
  Parsed p = parse("RTSP/1.0 200 OK\r\n", false);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("not an NTRIP/HTTP status line"), std::string::npos);

  p = parse("HTTP/1.1 OK\r\n", false);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("status code"), std::string::npos);

  p = parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\nZZ\r\n", true);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("bad chunk size line at offset 47"), std::string::npos)
      << p.status.error().message();

  p = parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n2\r\nabX", false);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("not followed by CR LF"), std::string::npos);

  p = parse("HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\nFFFFFFFFFFFF\r\n", false);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("exceeds"), std::string::npos);

  p = parse("HTTP/1.1 200 OK\r\nNoColonHere\r\n", false);
  ASSERT_FALSE(p.status.ok());

  std::string long_header = "HTTP/1.1 200 OK\r\nX: " + std::string(5000, 'a') + "\r\n\r\n";
  p = parse(long_header, false);
  ASSERT_FALSE(p.status.ok());
  EXPECT_NE(p.status.error().message().find("longer than 1024"), std::string::npos);
}

TEST(NtripParser, AfterAnErrorEveryByteIsDiscardedAndCounted) {
  ResponseParser parser;
  Collect sink;
  EXPECT_FALSE(parser.feed(as_bytes("garbage\r\n"), sink).ok());
  const Status again = parser.feed(as_bytes("ICY 200 OK\r\nDATA"), sink);
  EXPECT_FALSE(again.ok());
  EXPECT_TRUE(sink.data.empty());
  EXPECT_EQ(parser.stats().discarded_bytes, 16u);
  EXPECT_EQ(parser.stats().bytes_fed, 25u);
}

}  // namespace
}  // namespace gici::ntrip

namespace gici::ntrip {
namespace {

// Found by ntrip_response_fuzz: an error in the middle of a fed chunk left the
// rest of that chunk out of the byte accounting.
TEST(NtripParser, BytesAfterAnErrorInsideOneFeedAreCountedAsDiscarded) {
  const std::string reply = "HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n2\r\nabXYZ";
  for (bool bytewise : {false, true}) {
    Parsed p = parse(reply, bytewise);
    ASSERT_FALSE(p.status.ok());
    EXPECT_EQ(p.payload, "ab");
    EXPECT_EQ(p.stats.header_bytes + p.stats.payload_bytes + p.stats.discarded_bytes, reply.size());
  }
  ResponseParser parser;
  Collect sink;
  EXPECT_FALSE(parser.feed(as_bytes(reply), sink).ok());
  EXPECT_EQ(parser.stats().discarded_bytes, 3u);  // "XYZ"
}

}  // namespace
}  // namespace gici::ntrip
