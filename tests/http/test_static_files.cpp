// The dashboard's static files (api/server/static_files.hpp): MIME types, ETag and 304, the
// security headers, every traversal attempt we could think of (dot-dot, percent-encoding, a
// symlink out of the directory, a directory, a FIFO), the router's wiring (GET / and the
// fallback, 405 for other methods) and, over a real TCP socket, that static files need no
// token while the API still does.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "api/server/auth.hpp"
#include "api/server/router.hpp"
#include "api/server/static_files.hpp"
#include "fake_backend.hpp"
#include "test_server.hpp"

namespace calstand::test {
namespace {

using http::StaticFiles;
using http::StaticReply;

std::string header(const StaticReply& r, const std::string& name) {
  for (const auto& [n, v] : r.headers)
    if (n == name) return v;
  return {};
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A www directory with the files a dashboard has, and a secret beside it.
class StaticDir : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = make_temp_dir();
    www_ = root_ / "www";
    std::filesystem::create_directory(www_);
    write_text(www_ / "index.html", "<!doctype html><title>t</title>");
    write_text(www_ / "app.js", "export const x = 1;\n");
    write_text(www_ / "style.css", "body{}\n");
    write_text(www_ / "logo.svg", "<svg/>");
    write_text(www_ / "notes", "no extension");
    write_text(root_ / "secret.txt", "the token is hunter2");
    write_text(root_ / "chart.js", "/* chart */");
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  StaticFiles files() const { return StaticFiles(www_.string(), (root_ / "chart.js").string()); }

  std::filesystem::path root_, www_;
};

TEST_F(StaticDir, ServesIndexAtRootWithMimeTypes) {
  const auto f = files();
  const auto index = f.serve("/", "");
  EXPECT_EQ(index.reply.status, 200);
  EXPECT_EQ(index.reply.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(index.reply.body, "<!doctype html><title>t</title>");
  EXPECT_EQ(f.serve("/index.html", "").reply.body, index.reply.body);
  EXPECT_EQ(f.serve("/app.js", "").reply.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(f.serve("/style.css", "").reply.content_type, "text/css; charset=utf-8");
  EXPECT_EQ(f.serve("/logo.svg", "").reply.content_type, "image/svg+xml");
  const auto chart = f.serve("/js/chart.js", "");
  EXPECT_EQ(chart.reply.status, 200);
  EXPECT_EQ(chart.reply.body, "/* chart */");
  EXPECT_EQ(chart.reply.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(StaticFiles::mime_type("a.png"), "image/png");
  EXPECT_EQ(StaticFiles::mime_type("a.exe"), "");
  EXPECT_EQ(StaticFiles::mime_type(".js"), "");  // an extension alone is no name
}

TEST_F(StaticDir, EveryReplyCarriesTheSecurityHeaders) {
  const auto f = files();
  for (const char* path : {"/", "/app.js", "/missing.js", "/js/chart.js", "/../secret.txt"}) {
    const auto r = f.serve(path, "");
    const std::string csp = header(r, "Content-Security-Policy");
    EXPECT_NE(csp.find("default-src 'self'"), std::string::npos) << path;
    EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << path;
    EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << path;
    EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << path;
    EXPECT_EQ(csp.find("unsafe-eval"), std::string::npos) << path;
    EXPECT_EQ(header(r, "X-Content-Type-Options"), "nosniff") << path;
    EXPECT_EQ(header(r, "Referrer-Policy"), "no-referrer") << path;
  }
}

TEST_F(StaticDir, EtagAndIfNoneMatch) {
  const auto f = files();
  const auto first = f.serve("/app.js", "");
  const std::string etag = header(first, "ETag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(etag.front(), '"');
  EXPECT_EQ(etag.back(), '"');
  EXPECT_EQ(header(first, "Cache-Control"), "no-cache");
  EXPECT_EQ(header(f.serve("/app.js", ""), "ETag"), etag);  // stable

  for (const std::string& inm : {etag, "W/" + etag, "\"other\", " + etag, std::string("*")}) {
    const auto again = f.serve("/app.js", inm);
    EXPECT_EQ(again.reply.status, 304) << inm;
    EXPECT_TRUE(again.reply.body.empty());
    EXPECT_EQ(header(again, "ETag"), etag);
  }
  EXPECT_EQ(f.serve("/app.js", "\"other\"").reply.status, 200);
  EXPECT_NE(header(f.serve("/style.css", ""), "ETag"), etag);  // another file, another tag

  // A changed file gets a new tag, and the old tag no longer matches.
  write_text(www_ / "app.js", "export const x = 2; // longer\n");
  const auto changed = f.serve("/app.js", etag);
  EXPECT_EQ(changed.reply.status, 200);
  EXPECT_NE(header(changed, "ETag"), etag);
  EXPECT_EQ(changed.reply.body, "export const x = 2; // longer\n");
}

TEST_F(StaticDir, TraversalAttemptsAre404) {
  const auto f = files();
  // A symlink to a file outside, and one to a file inside (no symlink is followed).
  std::filesystem::create_symlink(root_ / "secret.txt", www_ / "leak.txt");
  std::filesystem::create_symlink(www_ / "app.js", www_ / "alias.js");
  std::filesystem::create_directory(www_ / "dir.js");
  ASSERT_EQ(::mkfifo((www_ / "pipe.js").c_str(), 0600), 0);
  for (const char* path : {"/../secret.txt",
                           "/..%2fsecret.txt",
                           "/%2e%2e/secret.txt",
                           "/%2e%2e%2fsecret.txt",
                           "/..",
                           "/.",
                           "//secret.txt",
                           "/./app.js",
                           "/leak.txt",
                           "/alias.js",
                           "/dir.js",
                           "/pipe.js",
                           "/notes",
                           "/.hidden.js",
                           "/app.js/",
                           "/sub/app.js",
                           "/js/../secret.txt",
                           "/js/chart.js/",
                           "/app.js%00.html",
                           "/APP.JS",
                           "/app.js\\..\\secret.txt",
                           "/ app.js",
                           "/missing.html",
                           "app.js",
                           ""}) {
    const auto r = f.serve(path, "");
    EXPECT_EQ(r.reply.status, 404) << path;
    EXPECT_EQ(r.reply.body.find("hunter2"), std::string::npos) << path;
    EXPECT_EQ(r.reply.content_type, "application/json") << path;
    EXPECT_TRUE(nlohmann::json::parse(r.reply.body).contains("error")) << path;
  }
  const std::string long_name(70, 'a');
  EXPECT_EQ(f.serve("/" + long_name + ".js", "").reply.status, 404);
}

TEST_F(StaticDir, StaticPathsAreDisjointFromTheApi) {
  EXPECT_TRUE(StaticFiles::is_static_path("/"));
  EXPECT_TRUE(StaticFiles::is_static_path("/app.js"));
  EXPECT_TRUE(StaticFiles::is_static_path("/js/chart.js"));
  for (const char* api : {"/metrics", "/v1/health", "/v1/stand", "/v1/sessions/a/positions.csv",
                          "/v1/sessions/a/samples/1.npy", "/v1", "/js/other.js", "/.env.txt"})
    EXPECT_FALSE(StaticFiles::is_static_path(api)) << api;
  http::BearerAuth auth(std::string("tok"));
  EXPECT_TRUE(auth.allows("/", ""));
  EXPECT_TRUE(auth.allows("/app.js", ""));
  EXPECT_FALSE(auth.allows("/metrics", ""));
  EXPECT_FALSE(auth.allows("/v1/stand", ""));
  EXPECT_FALSE(auth.allows("/v1/plans", ""));
}

TEST_F(StaticDir, EmptyWwwDirServesNothingButSays) {
  const StaticFiles off("", (root_ / "chart.js").string());
  const auto r = off.serve("/", "");
  EXPECT_EQ(r.reply.status, 404);
  EXPECT_NE(r.reply.body.find("www_dir"), std::string::npos);
}

TEST_F(StaticDir, RouterServesStaticRoutesAndRefusesOtherMethods) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::Router router(backend);
  EXPECT_EQ(router.route({"GET", "/", ""}).reply.status, 404);  // none configured
  router.serve_static(std::make_shared<StaticFiles>(files()));
  const auto index = router.route({"GET", "/?x=1", ""});
  EXPECT_EQ(index.reply.status, 200);
  EXPECT_EQ(index.reply.content_type, "text/html; charset=utf-8");
  const auto app = router.route({"GET", "/app.js", ""});
  EXPECT_EQ(app.reply.status, 200);
  std::string etag;
  for (const auto& [n, v] : app.headers)
    if (n == "ETag") etag = v;
  EXPECT_EQ(router.route({"GET", "/app.js", "", "", etag}).reply.status, 304);
  EXPECT_EQ(router.route({"GET", "/missing.js", ""}).reply.status, 404);
  EXPECT_EQ(router.route({"POST", "/", ""}).reply.status, 405);
  EXPECT_EQ(router.route({"DELETE", "/app.js", ""}).reply.status, 405);
  EXPECT_EQ(router.route({"GET", "/nothing", ""}).reply.status, 404);
  EXPECT_TRUE(backend.calls().empty());
  bool listed = false;
  for (const auto& r : http::Router::routes())
    listed = listed || (r.path == "/" && r.method == "GET");
  EXPECT_TRUE(listed);
}

// Over TCP with a token: the page and its files load without one, the API still needs it, and
// the reply's headers come through the connection (Cache-Control no-cache replaces no-store).
TEST_F(StaticDir, OverTcpStaticFilesNeedNoTokenTheApiDoes) {
  boost::asio::io_context io;
  FakeBackend backend(io);
  http::HttpServer server(io, backend, "tcp:127.0.0.1:0", std::string("s3cret"));
  server.serve_static(std::make_shared<StaticFiles>(files()));
  ASSERT_TRUE(server.start());
  std::thread thread([&] { io.run(); });
  const auto port = http::parse_listen_address(server.endpoint())->port;
  auto get = [&](const std::string& target, const std::string& extra) {
    return raw_exchange(
        "tcp:127.0.0.1:" + std::to_string(port),
        "GET " + target + " HTTP/1.1\r\nHost: x\r\n" + extra + "Connection: close\r\n\r\n");
  };
  const std::string index = get("/", "");
  EXPECT_EQ(status_of(index), 200) << index;
  EXPECT_NE(index.find("Content-Security-Policy: default-src 'self'"), std::string::npos);
  EXPECT_NE(index.find("X-Content-Type-Options: nosniff"), std::string::npos);
  EXPECT_NE(index.find("Cache-Control: no-cache"), std::string::npos);
  EXPECT_EQ(index.find("no-store"), std::string::npos);
  const auto tag_at = index.find("ETag: ");
  ASSERT_NE(tag_at, std::string::npos);
  const std::string etag = index.substr(tag_at + 6, index.find("\r\n", tag_at) - tag_at - 6);
  const std::string cached = get("/", "If-None-Match: " + etag + "\r\n");
  EXPECT_EQ(status_of(cached), 304) << cached;
  EXPECT_EQ(cached.find("<!doctype"), std::string::npos);
  EXPECT_EQ(status_of(get("/js/chart.js", "")), 200);
  EXPECT_EQ(status_of(get("/v1/stand", "")), 401);
  EXPECT_EQ(status_of(get("/metrics", "")), 401);
  EXPECT_EQ(status_of(get("/v1/stand", "Authorization: Bearer s3cret\r\n")), 200);
  boost::asio::post(io, [&] { server.stop(); });
  thread.join();
}

}  // namespace
}  // namespace calstand::test
