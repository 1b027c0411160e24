// The server's access rules on their own (CPU only): which origins may open
// a WebSocket, the connection caps, share tokens and the upload quotas of
// the catalog. The same rules are exercised end to end in HardeningGLTest.
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>

#include <gtest/gtest.h>
#include <unistd.h>

#include "obscura/net/ConnectionLimiter.h"
#include "obscura/net/OriginPolicy.h"
#include "obscura/session/DatasetCatalog.h"
#include "obscura/session/ShareRegistry.h"

namespace obscura {
namespace {

TEST(OriginPolicyTest, OwnOriginOnlyByDefault) {
    const std::vector<std::string> none;
    EXPECT_TRUE(originAllowed(std::nullopt, "127.0.0.1:8080", false, none));
    EXPECT_TRUE(originAllowed("http://127.0.0.1:8080", "127.0.0.1:8080", false, none));
    EXPECT_TRUE(originAllowed("HTTP://LOCALHOST:8080", "localhost:8080", false, none));
    EXPECT_TRUE(originAllowed("https://viewer.example", "viewer.example:443", true, none));
    EXPECT_FALSE(originAllowed("http://127.0.0.1:8080", "127.0.0.1:8080", true, none));
    EXPECT_FALSE(originAllowed("http://127.0.0.1:9999", "127.0.0.1:8080", false, none));
    EXPECT_FALSE(originAllowed("http://evil.example", "127.0.0.1:8080", false, none));
    EXPECT_FALSE(originAllowed("null", "127.0.0.1:8080", false, none));
    EXPECT_FALSE(originAllowed("http://127.0.0.1:8080", "", false, none));
}

TEST(OriginPolicyTest, AllowListReplacesTheOwnOrigin) {
    const std::vector<std::string> list{"https://ward.example"};
    EXPECT_TRUE(originAllowed("https://ward.example", "srv:8443", true, list));
    EXPECT_TRUE(originAllowed("https://ward.example:443", "srv:8443", true, list));
    EXPECT_FALSE(originAllowed("https://ward.example.evil", "srv:8443", true, list));
    EXPECT_FALSE(originAllowed("https://srv:8443", "srv:8443", true, list));
    EXPECT_TRUE(originAllowed("http://anything", "srv", false, {"*"}));
}

TEST(ConnectionLimiterTest, CapsPerAddressAndInAllAndGivesPlacesBack) {
    auto limiter = std::make_shared<ConnectionLimiter>(3, 2);
    auto a1 = limiter->admit("10.0.0.1");
    auto a2 = limiter->admit("10.0.0.1");
    EXPECT_TRUE(a1 && a2);
    EXPECT_EQ(limiter->admit("10.0.0.1"), nullptr);  // per address
    auto b1 = limiter->admit("10.0.0.2");
    EXPECT_TRUE(b1);
    EXPECT_EQ(limiter->admit("10.0.0.3"), nullptr);  // in all
    EXPECT_EQ(limiter->open(), 3u);
    a1.reset();
    EXPECT_TRUE(limiter->admit("10.0.0.3"));  // its place comes back when dropped
    auto a3 = limiter->admit("10.0.0.1");
    EXPECT_TRUE(a3);
    EXPECT_EQ(limiter->open(), 3u);
}

TEST(ShareRegistryTest, TokensAreRandomOwnedCappedAndRevocable) {
    ShareRegistry shares;
    std::set<std::string> seen;
    for (int i = 0; i < 4; ++i) {
        auto token = shares.create("owner", 4);
        ASSERT_TRUE(token);
        EXPECT_TRUE(std::regex_match(*token, std::regex("[0-9a-f]{32}")));
        EXPECT_TRUE(seen.insert(*token).second);
        EXPECT_EQ(shares.sessionOf(*token), "owner");
    }
    EXPECT_FALSE(shares.create("owner", 4));  // at the cap
    EXPECT_TRUE(shares.create("other", 4));
    const std::string first = *seen.begin();
    EXPECT_FALSE(shares.revoke(first, "other"));  // not the other's to revoke
    EXPECT_TRUE(shares.revoke(first, "owner"));
    EXPECT_FALSE(shares.sessionOf(first));
    EXPECT_FALSE(shares.sessionOf(first.substr(0, 31)));
    shares.removeSession("owner");
    for (const auto& token : seen) EXPECT_FALSE(shares.sessionOf(token));
}

class UploadQuotaTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = std::filesystem::temp_directory_path() /
              ("obscura-quota-unit-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir);
    }
    void TearDown() override { std::filesystem::remove_all(dir); }
    // A 4x4x4 uint8 NRRD in its own directory, as the session stores uploads.
    std::filesystem::path writeUpload(const std::string& name) {
        const auto sub = dir / name;
        std::filesystem::create_directories(sub);
        const auto file = sub / "v.nrrd";
        std::ofstream out(file, std::ios::binary);
        out << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n";
        out << std::string(64, '\x40');
        return file;
    }
    std::filesystem::path dir;
};

TEST_F(UploadQuotaTest, QuotasArePerOwnerAndInAllAndReleased) {
    DatasetCatalog catalog({}, dir);
    EXPECT_TRUE(catalog.reserveUploadBytes("a", 600, 1000, 1500));
    EXPECT_FALSE(catalog.reserveUploadBytes("a", 500, 1000, 1500));  // a's cap
    EXPECT_TRUE(catalog.reserveUploadBytes("b", 900, 1000, 1500));
    EXPECT_FALSE(catalog.reserveUploadBytes("c", 100, 1000, 1500));  // the total
    catalog.releaseUploadBytes("b", 900);
    EXPECT_TRUE(catalog.reserveUploadBytes("c", 100, 1000, 1500));
    EXPECT_EQ(catalog.uploadBytes(), 700u);
    EXPECT_FALSE(catalog.reserveUploadBytes("d", ~std::uint64_t{0}, ~std::uint64_t{0} - 1,
                                            ~std::uint64_t{0}));  // no overflow
}

// A first request over the cap: the refusal says what the session holds
// (nothing). ASan found the message read the owner's entry after erasing it.
TEST_F(UploadQuotaTest, FirstRequestOverTheCapIsRefusedCleanly) {
    DatasetCatalog catalog({}, dir);
    const Status refused = catalog.reserveUploadBytes("new", 2000, 1000, 5000);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.message().find("and holds 0"), std::string::npos) << refused.message();
    EXPECT_EQ(catalog.uploadBytes(), 0u);
    EXPECT_TRUE(catalog.reserveUploadBytes("new", 1000, 1000, 5000));
}

TEST_F(UploadQuotaTest, UploadsArePrivateAndGoWithTheirOwner) {
    DatasetCatalog catalog({}, dir);
    const auto file = writeUpload("1");
    ASSERT_TRUE(catalog.reserveUploadBytes("a", 200, 1000, 1000));
    auto added = catalog.addUpload("upload:x", file, "a", 200);
    ASSERT_TRUE(added) << added.message();
    EXPECT_TRUE(catalog.open("upload:x", "a"));
    EXPECT_FALSE(catalog.open("upload:x", "b"));
    EXPECT_TRUE(catalog.uploadId("x", "b"));  // b may use the same name
    EXPECT_FALSE(catalog.uploadId("x", "a"));
    auto listedBy = [&](const std::string& who) {
        int n = 0;
        for (const auto& d : catalog.list(who)) n += d.id == "upload:x" ? 1 : 0;
        return n;
    };
    EXPECT_EQ(listedBy("a"), 1);
    EXPECT_EQ(listedBy("b"), 0);
    catalog.releaseUploads("a");
    EXPECT_FALSE(catalog.open("upload:x", "a"));
    EXPECT_FALSE(std::filesystem::exists(file.parent_path()));
    EXPECT_EQ(catalog.uploadBytes(), 0u);
}

TEST_F(UploadQuotaTest, ExpiredUploadsAreRemoved) {
    DatasetCatalog catalog({}, dir);
    const auto file = writeUpload("2");
    ASSERT_TRUE(catalog.reserveUploadBytes("a", 100, 1000, 1000));
    ASSERT_TRUE(catalog.addUpload("upload:y", file, "a", 100));
    catalog.expireUploads(std::chrono::hours(1));
    EXPECT_TRUE(catalog.open("upload:y", "a"));
    catalog.expireUploads(std::chrono::seconds(0));
    EXPECT_FALSE(catalog.open("upload:y", "a"));
    EXPECT_FALSE(std::filesystem::exists(file));
    EXPECT_EQ(catalog.uploadBytes(), 0u);
}

}  // namespace
}  // namespace obscura
