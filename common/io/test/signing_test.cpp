#include "auvmap/common/signing.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

namespace fs = std::filesystem;

// A directory with Ed25519 keys for vehicles 1 and 2, made by the openssl
// command as `auvmap certs` makes them.
class Signing : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("auvmap-signing-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    for (int id : {1, 2}) {
      const std::string base = (dir_ / ("agent-" + std::to_string(id))).string();
      ASSERT_EQ(std::system(("openssl genpkey -algorithm ed25519 -out " + base + ".sign.key 2>/dev/null").c_str()), 0);
      ASSERT_EQ(std::system(("openssl pkey -in " + base + ".sign.key -pubout -out " + base + ".sign.pub").c_str()), 0);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Key(int id) { return (dir_ / ("agent-" + std::to_string(id) + ".sign.key")).string(); }
  static PointMeasurement Sample(std::uint16_t origin) {
    PointMeasurement m;
    m.origin = origin;
    m.seq = 42;
    m.t_s = 17.0;
    m.p_W = Vector3(10.5, 20.25, 3.0);
    m.p_cov << 0.5, 0.1, 0.0, 0.1, 0.4, 0.0, 0.0, 0.0, 0.01;
    m.value = 10.375;
    m.noise_variance = 0.01;
    return m;
  }
  static fs::path dir_;
};
fs::path Signing::dir_;

TEST_F(Signing, ASignedMeasurementVerifies) {
  MeasurementSigner signer(1, Key(1));
  MeasurementVerifier verifier(dir_.string());
  EXPECT_EQ(verifier.origins(), 2u);
  PointMeasurement m = Sample(1);
  signer.Sign(m);
  EXPECT_EQ(verifier.Verify(m), SignatureCheck::kValid);
}

TEST_F(Signing, EveryAlteredFieldIsCaught) {
  MeasurementSigner signer(1, Key(1));
  MeasurementVerifier verifier(dir_.string());
  PointMeasurement m = Sample(1);
  signer.Sign(m);
  const auto altered = [&](auto change) {
    PointMeasurement x = m;
    change(x);
    return verifier.Verify(x);
  };
  EXPECT_EQ(altered([](PointMeasurement& x) { x.seq += 1; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.t_s += 1e-9; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.p_W.y() += 0.01; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.p_cov(1, 2) = x.p_cov(2, 1) = 0.001; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.value = 99.0; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.noise_variance = 1e-6; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.signature[10] ^= 1; }), SignatureCheck::kInvalid);
  // Claimed for another origin: vehicle 2's key does not verify vehicle 1's signature.
  EXPECT_EQ(altered([](PointMeasurement& x) { x.origin = 2; }), SignatureCheck::kInvalid);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.origin = 7; }), SignatureCheck::kUnknownOrigin);
  EXPECT_EQ(altered([](PointMeasurement& x) { x.signature.fill(0); }), SignatureCheck::kUnsigned);
}

TEST_F(Signing, AnotherVehiclesKeyIsNotTheOrigins) {
  MeasurementSigner impostor(2, Key(2));
  MeasurementVerifier verifier(dir_.string());
  PointMeasurement m = Sample(2);
  impostor.Sign(m);
  m.origin = 1;  // vehicle 2 passing off its own measurement as vehicle 1's
  EXPECT_EQ(verifier.Verify(m), SignatureCheck::kInvalid);
}

// Ed25519 is deterministic: the signature over any bytes (an acoustic
// batch's) is the one the openssl command makes with the same key.
TEST_F(Signing, BytesAreSignedAsOpensslSignsThemAndVerifiedByOrigin) {
  const MeasurementSigner signer(1, Key(1));
  const MeasurementVerifier verifier(dir_.string());
  const std::vector<std::uint8_t> msg = {'a', 'u', 'v', 0, 1, 2, 255, 7};
  const std::array<std::uint8_t, 64> sig = signer.SignBytes(msg);
  const fs::path in = dir_ / "msg.bin", out = dir_ / "msg.sig";
  {
    std::FILE* f = std::fopen(in.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fwrite(msg.data(), 1, msg.size(), f);
    std::fclose(f);
  }
  ASSERT_EQ(std::system(("openssl pkeyutl -sign -rawin -inkey " + Key(1) + " -in " + in.string() + " -out " +
                         out.string()).c_str()),
            0);
  std::array<std::uint8_t, 64> theirs{};
  std::FILE* f = std::fopen(out.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(std::fread(theirs.data(), 1, theirs.size(), f), 64u);
  std::fclose(f);
  EXPECT_EQ(sig, theirs);
  EXPECT_EQ(verifier.VerifyBytes(1, msg, sig), SignatureCheck::kValid);
  EXPECT_EQ(verifier.VerifyBytes(2, msg, sig), SignatureCheck::kInvalid);
  EXPECT_EQ(verifier.VerifyBytes(9, msg, sig), SignatureCheck::kUnknownOrigin);
  std::vector<std::uint8_t> altered = msg;
  altered[3] = 1;
  EXPECT_EQ(verifier.VerifyBytes(1, altered, sig), SignatureCheck::kInvalid);
}

TEST_F(Signing, TheSignedBytesAreFixed) {
  // origin, seq, t, p, the upper triangle of the covariance, value, R:
  // the tag (22 bytes with its zero), 2 + 8 and 12 doubles.
  EXPECT_EQ(SignedBytes(Sample(1)).size(), 22u + 2u + 8u + 12u * 8u);
  PointMeasurement a = Sample(1), b = Sample(1);
  b.p_cov(1, 0) = 0.3;  // the lower triangle is not signed (the covariance is symmetric)
  EXPECT_EQ(SignedBytes(a), SignedBytes(b));
}

TEST_F(Signing, BadKeysAreRefusedWithTheFile) {
  EXPECT_THROW(MeasurementSigner(1, (dir_ / "missing.key").string()), InputError);
  const std::string pub = (dir_ / "agent-1.sign.pub").string();
  try {
    MeasurementSigner s(1, pub);  // a public key is not a private one
    FAIL() << "accepted a public key";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("agent-1.sign.pub: must be an Ed25519 private key"), std::string::npos) << e.what();
  }
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  EXPECT_THROW(MeasurementVerifier v(empty.string()), InputError);
}

// A withdrawal list signed by a fleet authority made here with the openssl
// command, as `auvmap withdraw` signs it; `dir` gets ca.pem and
// withdrawn.p7s.
void SignWithdrawals(const fs::path& dir, const std::string& text, const fs::path& ca_dir) {
  std::FILE* f = std::fopen((ca_dir / "withdrawn.txt").c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  const std::string c = ca_dir.string();
  ASSERT_EQ(std::system(("cd '" + c + "' && [ -f ca.key ] || openssl req -x509 -newkey ec -pkeyopt "
                         "ec_paramgen_curve:P-256 -nodes -days 1 -subj /CN=test-authority -keyout ca.key -out ca.pem "
                         "2> /dev/null")
                            .c_str()),
            0);
  ASSERT_EQ(std::system(("cd '" + c + "' && openssl smime -sign -in withdrawn.txt -text -out '" +
                         (dir / "withdrawn.p7s").string() + "' -signer ca.pem -inkey ca.key && cp ca.pem '" +
                         (dir / "ca.pem").string() + "'")
                            .c_str()),
            0);
}

TEST(Withdrawals, TheListIsReadAsWrittenAndBadLinesAreNamed) {
  const std::string key(64, 'a');
  WithdrawalList list;
  list.revision = 3;
  list.entries.push_back({"agent-2", "CN=0123abcd", key, 30.5});
  const WithdrawalList back = ParseWithdrawals(FormatWithdrawals(list), "w.txt");
  EXPECT_EQ(back.revision, 3u);
  ASSERT_EQ(back.entries.size(), 1u);
  EXPECT_EQ(back.entries[0].identity, "agent-2");
  EXPECT_EQ(back.entries[0].subject, "CN=0123abcd");
  EXPECT_EQ(back.entries[0].signing_key_sha256, key);
  EXPECT_EQ(back.entries[0].from_t_s, 30.5);
  auto refusal = [](const std::string& text) {
    try {
      ParseWithdrawals(text, "w.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string head = "auvmap withdrawals v1\nrevision 1\n";
  EXPECT_EQ(refusal("revision 1\n"), "w.txt:1: 'revision 1': must begin with 'auvmap withdrawals v1'");
  EXPECT_EQ(refusal("auvmap withdrawals v1\n"), "w.txt: revision: missing");
  EXPECT_EQ(refusal(head + "withdraw sim subject=CN=x signing_key_sha256=" + key + " from_t_s=1\n"),
            "w.txt:3: identity = sim: must be agent-<id> (a vehicle's)");
  EXPECT_EQ(refusal(head + "withdraw agent-2 subject=CN=x signing_key_sha256=abc from_t_s=1\n"),
            "w.txt:3: signing_key_sha256 = abc: must be 64 lower-case hex digits");
  EXPECT_EQ(refusal(head + "withdraw agent-2 subject=CN=x signing_key_sha256=" + key + " from_t_s=-4\n"),
            "w.txt:3: from_t_s = -4: must be a mission time >= 0 s");
  EXPECT_EQ(refusal(head + "withdraw agent-2 subject=CN=x signing_key_sha256=" + key + " from_t_s=1\nwithdraw agent-2 subject=CN=x signing_key_sha256=" + key + " from_t_s=2\n"),
            "w.txt:4: agent-2: withdrawn twice");
  EXPECT_EQ(refusal(head + "allow agent-2\n"), "w.txt:3: 'allow': must be revision or withdraw");
}

// Fast DDS's identity tokens carry a subject in OpenSSL's one-line form,
// the list in RFC 2253: both printed here by openssl itself, from one
// certificate with several attributes, must give one key.
TEST_F(Signing, ASubjectPrintedEitherWayGivesOneKey) {
  const std::string d = dir_.string();
  ASSERT_EQ(std::system(("cd '" + d + "' && openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 1 "
                         "-subj '/C=NO/O=Fleet, North/CN=0123abcd' -keyout s.key -out s.pem 2> /dev/null && "
                         "openssl x509 -in s.pem -noout -subject -nameopt compat > one-line.txt && "
                         "openssl x509 -in s.pem -noout -subject -nameopt RFC2253 > rfc2253.txt")
                            .c_str()),
            0);
  auto printed = [&](const std::string& file) {
    std::string line = ReadTextFile((dir_ / file).string(), "subject");
    line = line.substr(line.find('=') + 1);  // "subject="
    while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
    return line;
  };
  const std::string one_line = printed("one-line.txt"), rfc2253 = printed("rfc2253.txt");
  EXPECT_EQ(one_line, "/C=NO/O=Fleet, North/CN=0123abcd");
  EXPECT_EQ(rfc2253, "CN=0123abcd,O=Fleet\\, North,C=NO");
  EXPECT_EQ(SubjectKey(one_line), "/C=NO/O=Fleet, North/CN=0123abcd");
  EXPECT_EQ(SubjectKey(rfc2253), SubjectKey(one_line));
  EXPECT_EQ(SubjectKey("cn=0123abcd"), SubjectKey("/CN=0123abcd"));
  EXPECT_NE(SubjectKey("CN=0123abcd"), SubjectKey("CN=0123abce"));
  EXPECT_EQ(SubjectKey(""), "");
  EXPECT_EQ(SubjectKey("CN=x,junk"), "");
  EXPECT_EQ(SubjectKey("/=x"), "");
}

TEST_F(Signing, AWithdrawnKeysLaterMeasurementsAreRefusedAndOnlyTheAuthoritysListCounts) {
  const fs::path dir = dir_ / "withdrawn", ca = dir_ / "authority";
  fs::create_directories(dir);
  fs::create_directories(ca);
  for (const char* f : {"agent-1.sign.pub", "agent-2.sign.pub"}) fs::copy_file(dir_ / f, dir / f);
  const std::string key2 = KeyFingerprint((dir / "agent-2.sign.pub").string());
  EXPECT_EQ(key2.size(), 64u);
  EXPECT_NE(key2, KeyFingerprint((dir / "agent-1.sign.pub").string()));
  SignWithdrawals(dir, "auvmap withdrawals v1\nrevision 1\nwithdraw agent-2 subject=CN=x signing_key_sha256=" + key2 +
                           " from_t_s=20\n", ca);
  MeasurementVerifier verifier(dir.string());
  EXPECT_EQ(verifier.withdrawals().revision, 1u);
  ASSERT_TRUE(verifier.WithdrawnFrom(2));
  EXPECT_EQ(*verifier.WithdrawnFrom(2), 20.0);
  EXPECT_FALSE(verifier.WithdrawnFrom(1));
  MeasurementSigner signer2(2, Key(2)), signer1(1, Key(1));
  PointMeasurement before = Sample(2), after = Sample(2), other = Sample(1);
  before.t_s = 19.9;
  after.t_s = 20.0;
  other.t_s = 25.0;
  signer2.Sign(before);
  signer2.Sign(after);
  signer1.Sign(other);
  EXPECT_EQ(verifier.Verify(before), SignatureCheck::kValid);  // taken before its withdrawal
  EXPECT_EQ(verifier.Verify(after), SignatureCheck::kWithdrawn);
  EXPECT_EQ(verifier.Verify(other), SignatureCheck::kValid);
  EXPECT_NE(verifier.WhyNot(2, {1, 2, 3}, signer2.SignBytes({1, 2, 3})), "");  // its acoustic batches too
  EXPECT_EQ(verifier.WhyNot(1, {1, 2, 3}, signer1.SignBytes({1, 2, 3})), "");
  // An older revision does not replace the list held.
  EXPECT_FALSE(verifier.Withdraw(WithdrawalList{1, {}}));
  EXPECT_TRUE(verifier.WithdrawnFrom(2));

  // Altered after signing: refused, naming the file.
  const std::string text = ReadTextFile((dir / "withdrawn.p7s").string(), "list");
  const auto at = text.find("from_t_s=20");
  ASSERT_NE(at, std::string::npos);
  std::string altered = text;
  altered.replace(at, 11, "from_t_s=90");
  EXPECT_THROW(VerifiedContent(altered, (dir / "ca.pem").string(), "withdrawn.p7s"), InputError);
  // Signed by another authority: refused.
  const fs::path other_ca = dir_ / "other-authority";
  fs::create_directories(other_ca);
  const fs::path elsewhere = dir_ / "elsewhere";
  fs::create_directories(elsewhere);
  SignWithdrawals(elsewhere, "auvmap withdrawals v1\nrevision 1\n", other_ca);
  const std::string foreign = ReadTextFile((elsewhere / "withdrawn.p7s").string(), "list");
  try {
    VerifiedContent(foreign, (dir / "ca.pem").string(), "withdrawn.p7s");
    ADD_FAILURE() << "another authority's list was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("withdrawn.p7s: its signature is not the fleet authority's"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace auvmap
