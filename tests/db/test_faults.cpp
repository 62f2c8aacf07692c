// Bad files and bad media: a truncated copy, a file that is not SQLite, a read-only folder and
// a full disk each give a clear error naming the file, and leave the stored data intact.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "db/store.h"
#include "tests/db/db_test_util.h"

namespace fs = std::filesystem;
using namespace pm::db;
using pm::db::test::ChildProcess;
using pm::db::test::fileBytes;
using pm::db::test::ScratchDir;
using pm::db::test::syntheticFrame;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A store with a panel type, an active calibration and a 50-frame run, closed cleanly.
struct Populated {
  int64_t run = 0, calibration = 0;
};
Populated populate(const std::string& dir) {
  Populated p;
  auto s = Store::open(dir);
  EXPECT_TRUE(s.ok()) << (s ? "" : s.message());
  auto pt = s->upsertPanelType({.name = "door", .init_folder = "init/door", .mf_count = 10});
  p.calibration = *s->addCalibration({.kind = kCalibStereo, .file = "rig.yaml", .active = true});
  p.run = *s->beginRun({.panel_type_id = *pt});
  std::vector<FrameRecord> frames;
  for (int i = 0; i < 50; ++i) frames.push_back(syntheticFrame(p.run, i));
  EXPECT_TRUE(s->appendFrames(frames).ok());
  EXPECT_TRUE(s->finishRun(p.run, kRunCompleted, R"({"frames":50})").ok());
  return p;
}

void expectPopulatedIntact(const std::string& dir, const Populated& p, OpenMode mode = OpenMode::ReadOnly) {
  auto s = Store::open(dir, mode);
  ASSERT_TRUE(s.ok()) << s.message();
  auto problems = s->check();
  ASSERT_TRUE(problems.ok()) << problems.message();
  for (const auto& line : *problems) EXPECT_TRUE(contains(line, "does not exist")) << line;  // only files
  auto frames = s->frames(p.run);
  ASSERT_TRUE(frames.ok());
  ASSERT_EQ(frames->size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(pm::db::test::sameFrame((*frames)[i], syntheticFrame(p.run, i)));
  EXPECT_EQ((*s->activeCalibration(kCalibStereo))->id, p.calibration);
  EXPECT_EQ((**s->panelType("door")).mf_count, 10);
}

// Mounts for the tests (they run as root). Unmounted (lazily) on destruction.
class ScopedMount {
 public:
  ~ScopedMount() {
    if (!target_.empty()) ::umount2(target_.c_str(), MNT_DETACH);
  }
  // PANELMARK_TEST_NO_MOUNT=1 exercises the fallbacks used where mounting is not allowed.
  static bool allowed(std::string* why) {
    const char* no = std::getenv("PANELMARK_TEST_NO_MOUNT");
    if (no && *no == '1') *why = "PANELMARK_TEST_NO_MOUNT=1";
    return !(no && *no == '1');
  }
  static bool tmpfs(ScopedMount& m, const std::string& target, const std::string& size, std::string* why) {
    if (!allowed(why)) return false;
    if (::mount("tmpfs", target.c_str(), "tmpfs", 0, ("size=" + size).c_str()) != 0) {
      *why = std::string("mount tmpfs: ") + std::strerror(errno);
      return false;
    }
    m.target_ = target;
    return true;
  }
  static bool readOnlyBind(ScopedMount& m, const std::string& source, const std::string& target, std::string* why) {
    if (!allowed(why)) return false;
    if (::mount(source.c_str(), target.c_str(), nullptr, MS_BIND, nullptr) != 0) {
      *why = std::string("bind mount: ") + std::strerror(errno);
      return false;
    }
    m.target_ = target;
    if (::mount(nullptr, target.c_str(), nullptr, MS_REMOUNT | MS_BIND | MS_RDONLY, nullptr) != 0) {
      *why = std::string("read-only remount: ") + std::strerror(errno);
      return false;
    }
    return true;
  }

 private:
  std::string target_;
};

// chattr +i / -i: even root cannot create, write or delete files under an immutable folder.
bool setImmutable(const std::string& path, bool on) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (ok) {
    flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
    ok = ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return ok;
}

}  // namespace

TEST(StoreFaults, ATruncatedCopyIsRefusedAndLeftAsItWas) {
  ScratchDir d;
  populate(d.path());
  const std::string db = d / kStoreFileName;
  ASSERT_FALSE(fs::exists(db + "-wal"));  // clean close: everything is in the main file
  const auto size = fs::file_size(db);
  fs::resize_file(db, size / 2);  // a half-finished copy
  const auto before = fileBytes(db);
  for (OpenMode mode : {OpenMode::Create, OpenMode::ReadWrite, OpenMode::ReadOnly}) {
    auto s = Store::open(d.path(), mode);
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), db)) << s.message();
    EXPECT_TRUE(contains(s.message(), "truncated")) << s.message();
  }
  EXPECT_EQ(fileBytes(db), before);
  EXPECT_FALSE(fs::exists(db + "-wal"));

  // Cut inside the header itself.
  fs::resize_file(db, 40);
  auto s = Store::open(d.path(), OpenMode::ReadWrite);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(contains(s.message(), db)) << s.message();
  EXPECT_EQ(fs::file_size(db), 40u);
}

TEST(StoreFaults, AFileThatIsNotSqliteIsRefusedAndLeftAsItWas) {
  ScratchDir d;
  const std::string db = d / kStoreFileName;
  { std::ofstream(db) << "station notes: this is a text file someone saved as panelmark.db\n"; }
  const auto before = fileBytes(db);
  for (OpenMode mode : {OpenMode::Create, OpenMode::ReadWrite, OpenMode::ReadOnly}) {
    auto s = Store::open(d.path(), mode);
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), db)) << s.message();
    EXPECT_TRUE(contains(s.message(), "not an SQLite database")) << s.message();
  }
  EXPECT_EQ(fileBytes(db), before);
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path()), fs::directory_iterator()), 1);  // no -wal/-shm

  // Garbage after a valid-looking magic (a damaged header): SQLite's own check, same rules.
  std::string fake(8192, '\x5a');
  std::memcpy(fake.data(), "SQLite format 3", 16);
  { std::ofstream(db, std::ios::binary) << fake; }
  auto s = Store::open(d.path(), OpenMode::ReadWrite);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(contains(s.message(), db)) << s.message();
  EXPECT_EQ(fileBytes(db), std::vector<char>(fake.begin(), fake.end()));
}

// A read-only folder. Root ignores permission bits, so the folder is made read-only for root
// too: a read-only bind mount (preferred), else the immutable attribute (chattr +i).
TEST(StoreFaults, AReadOnlyFolderGivesAClearErrorAndCanStillBeRead) {
  ScratchDir d, view;
  const Populated p = populate(d.path());
  const auto before = fileBytes(d / kStoreFileName);
  ScopedMount mount;
  std::string why, store_dir = view.path();
  bool immutable = false;
  if (!ScopedMount::readOnlyBind(mount, d.path(), view.path(), &why)) {
    store_dir = d.path();
    immutable = setImmutable(d / kStoreFileName, true) && setImmutable(d.path(), true);
    if (!immutable) {
      setImmutable(d.path(), false);
      setImmutable(d / kStoreFileName, false);
      GTEST_SKIP() << "cannot make a folder read-only for root here (" << why << "; chattr +i failed)";
    }
    std::printf("read-only folder by chattr +i (%s)\n", why.c_str());
  }
  const std::string db = store_dir + "/" + kStoreFileName;
  for (OpenMode mode : {OpenMode::Create, OpenMode::ReadWrite}) {
    auto s = Store::open(store_dir, mode);
    ASSERT_FALSE(s.ok());
    EXPECT_TRUE(contains(s.message(), db)) << s.message();
    EXPECT_TRUE(contains(s.message(), "read-only") || contains(s.message(), "writable")) << s.message();
  }
  // Reading still works: an engineer can inspect a store on read-only media.
  {
    auto s = Store::open(store_dir, OpenMode::ReadOnly);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(*s->frameCount(p.run), 50);
    auto w = s->upsertPanelType({.name = "new", .init_folder = "x"});
    ASSERT_FALSE(w.ok());
    EXPECT_TRUE(contains(w.message(), "readonly") || contains(w.message(), "read-only")) << w.message();
  }
  if (immutable) {
    setImmutable(d.path(), false);
    setImmutable(d / kStoreFileName, false);
  }
  EXPECT_EQ(fileBytes(d / kStoreFileName), before);
  expectPopulatedIntact(d.path(), p, OpenMode::ReadWrite);
}

// A full disk: a 512 KiB tmpfs (preferred); where mounting is not allowed, RLIMIT_FSIZE with
// SIGXFSZ ignored, under which write() fails with EFBIG exactly where a full disk fails with
// ENOSPC (SQLite then reports an I/O error instead of "disk is full").
TEST(StoreFaults, AFullDiskStopsTheRecorderWithAClearErrorAndKeepsEveryCommittedFrame) {
  ScratchDir d;
  ScopedMount mount;
  std::string why;
  const bool tmpfs = ScopedMount::tmpfs(mount, d.path(), "512k", &why);
  if (!tmpfs) std::printf("no tmpfs (%s): simulating the full disk with RLIMIT_FSIZE\n", why.c_str());
  const std::string db = d / kStoreFileName;
  const Populated p = populate(d.path());

  // 1. A recorder fills the disk: it must stop with an error naming the file.
  std::vector<std::string> args = {pm::db::test::binDir() + "/db_test_writer", "record", "--store", d.path(),
                                   "--run", std::to_string(p.run), "--start", "50", "--batch", "16",
                                   "--interval-ms", "2", "--pace-us", "50"};
  if (!tmpfs) {
    auto sz = [&](const std::string& f) { return fs::exists(f) ? fs::file_size(f) : 0; };
    const auto limit = std::max(sz(db), sz(db + "-wal")) + 256 * 1024;
    args.insert(args.end(), {"--fsize-limit", std::to_string(limit)});
  }
  auto child = ChildProcess::spawn(args);
  const std::string out = child.readAll();
  const int status = child.wait();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << "the writer did not fail: " << out.substr(0, 300);
  const auto err_at = out.find("ERROR ");
  ASSERT_NE(err_at, std::string::npos);
  const std::string error = out.substr(err_at);
  EXPECT_TRUE(contains(error, db)) << error;
  EXPECT_TRUE(contains(error, "not stored")) << error;
  if (tmpfs) EXPECT_TRUE(contains(error, "disk holding the store is full")) << error;
  else EXPECT_TRUE(contains(error, "I/O error")) << error;
  std::set<int64_t> committed;
  std::istringstream lines(out.substr(0, err_at));
  for (std::string line; std::getline(lines, line);) committed.insert(std::stoll(line));
  EXPECT_GT(committed.size(), 20u) << "the disk filled before the test recorded anything";

  // 2. Still full (tmpfs: fill the last bytes; rlimit: no write past byte 1): configuration
  //    changes fail cleanly and change nothing.
  const std::string filler = d / "filler";
  rlimit saved{};
  ::getrlimit(RLIMIT_FSIZE, &saved);
  auto sig = std::signal(SIGXFSZ, SIG_IGN);
  {
    auto s = Store::open(d.path(), OpenMode::ReadWrite);
    ASSERT_TRUE(s.ok()) << s.message();
    if (tmpfs) {
      std::ofstream f(filler, std::ios::binary);
      std::string block(4096, 'x');
      while (f.write(block.data(), block.size())) {}
    } else {
      rlimit r = saved;
      r.rlim_cur = 1;  // no file may grow or be rewritten past its first byte
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    // 1 MiB: more than the whole disk, so it cannot fit in WAL space SQLite already owns.
    auto add = s->addCalibration({.kind = kCalibStereo, .file = "new-rig.yaml",
                                  .metrics_json = std::string(1 << 20, ' ') + "{}", .active = true});
    ::setrlimit(RLIMIT_FSIZE, &saved);
    ASSERT_FALSE(add.ok()) << "a 1 MiB write succeeded on a full 512 KiB disk";
    EXPECT_TRUE(contains(add.message(), db)) << add.message();
    auto active = s->activeCalibration(kCalibStereo);
    ASSERT_TRUE(active.ok()) << active.message();
    EXPECT_EQ((*active)->id, p.calibration);
  }
  // 3. Every committed frame is there, exactly; nothing is damaged.
  {
    auto s = Store::open(d.path(), OpenMode::ReadOnly);
    ASSERT_TRUE(s.ok()) << s.message();
    auto ic = s->database().prepare("PRAGMA integrity_check");
    ASSERT_TRUE(*ic->step());
    EXPECT_EQ(ic->columnText(0), "ok");
    auto frames = s->frames(p.run);
    ASSERT_TRUE(frames.ok()) << frames.message();
    std::set<int64_t> stored;
    for (const auto& f : *frames) {
      stored.insert(f.index);
      EXPECT_TRUE(pm::db::test::sameFrame(f, syntheticFrame(p.run, f.index)));
    }
    for (int64_t i : committed) EXPECT_TRUE(stored.count(i)) << "committed frame " << i << " lost";
    for (int64_t i = 0; i < 50; ++i) EXPECT_TRUE(stored.count(i));
  }
  // 4. With space again (the engineer frees some: here the tmpfs grows to 4 MiB) the store
  //    takes writes as before.
  fs::remove(filler);
  if (tmpfs) {
    ASSERT_EQ(::mount("tmpfs", d.path().c_str(), "tmpfs", MS_REMOUNT, "size=4m"), 0) << std::strerror(errno);
  }
  std::signal(SIGXFSZ, sig);
  {
    auto s = Store::open(d.path(), OpenMode::ReadWrite);
    ASSERT_TRUE(s.ok()) << s.message();
    auto id = s->addCalibration({.kind = kCalibStereo, .file = "new-rig.yaml", .active = true});
    ASSERT_TRUE(id.ok()) << id.message();
    EXPECT_EQ((*s->activeCalibration(kCalibStereo))->id, *id);
  }
}
