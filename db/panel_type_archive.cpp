#include "db/panel_type_archive.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace pm::db {
namespace {

constexpr int kArchiveFormat = 1;
constexpr const char* kInitPrefix = "init/";

Expected<std::vector<char>> readWholeFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return makeError(p.string() + ": cannot be read: " + std::strerror(errno));
  std::vector<char> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return makeError(p.string() + ": read error");
  return data;
}

// Writes and fsyncs, so that a committed import never points at files still in the page cache.
Status writeFileSynced(const fs::path& p, const void* data, size_t n) {
  const int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return makeError(p.string() + ": cannot create: " + std::strerror(errno));
  const char* c = static_cast<const char*>(data);
  size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, c + done, n - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string m = p.string() + ": write failed: " + std::strerror(errno);
      ::close(fd);
      return makeError(m);
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    return makeError(p.string() + ": fsync/close failed: " + std::strerror(errno));
  return {};
}

void syncDir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// A safe archive member name: relative, no "..", no empty parts.
bool safeRelative(const std::string& name) {
  if (name.empty() || name.front() == '/') return false;
  for (const auto& part : fs::path(name))
    if (part == ".." || part == "." || part.empty()) return false;
  return true;
}

std::string folderSafe(const std::string& name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return s;
}

}  // namespace

Expected<ExportSummary> exportPanelType(Store& store, const std::string& name, const std::string& archive_path) {
  auto pt = store.panelType(name);
  if (!pt) return pt.error();
  if (!*pt) return makeError(store.dbPath() + ": no panel type named '" + name + "'");
  const fs::path folder = store.resolve((*pt)->init_folder);
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    return makeError("panel type '" + name + "': initialization folder " + folder.string() + " does not exist");
  if (fs::exists(archive_path, ec)) return makeError(archive_path + ": already exists; not overwriting it");

  const std::string tmp = archive_path + ".part-" + std::to_string(::getpid());
  fs::remove(tmp, ec);
  ExportSummary summary{name, 0, 0};
  Status result = [&]() -> Status {
    auto db = Database::open(tmp, OpenFlags::ReadWriteCreate);
    if (!db) return db.error();
    if (auto s = db->exec("PRAGMA journal_mode = DELETE; BEGIN;"
                          "CREATE TABLE sqlar(name TEXT PRIMARY KEY, mode INT, mtime INT, sz INT, data BLOB);"
                          "CREATE TABLE panelmark_export(key TEXT PRIMARY KEY, value TEXT NOT NULL);");
        !s)
      return s;
    nlohmann::json manifest{{"format", kArchiveFormat},
                            {"name", (*pt)->name},
                            {"mf_count", (*pt)->mf_count},
                            {"options", nlohmann::json::parse((*pt)->options_json)},
                            {"created_at", (*pt)->created_at},
                            {"source_store", store.dir()},
                            {"exported_by", store.user()}};
    auto ms = db->prepare("INSERT INTO panelmark_export(key, value) VALUES('manifest', ?)");
    if (!ms) return ms.error();
    if (auto s = ms->bind(1, manifest.dump(2)).run(); !s) return s;
    auto ins = db->prepare("INSERT INTO sqlar(name, mode, mtime, sz, data) VALUES(?, ?, ?, ?, ?)");
    if (!ins) return ins.error();
    for (auto it = fs::recursive_directory_iterator(folder, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      const fs::path p = it->path();
      const std::string rel = kInitPrefix + fs::relative(p, folder).generic_string();
      struct stat stt {};
      if (::stat(p.c_str(), &stt) != 0) return makeError(p.string() + ": " + std::strerror(errno));
      ins->reset();
      ins->bind(1, rel).bind(2, int64_t(stt.st_mode)).bind(3, int64_t(stt.st_mtime));
      if (S_ISDIR(stt.st_mode)) {
        ins->bind(4, int64_t(0)).bindNull(5);
      } else if (S_ISREG(stt.st_mode)) {
        auto data = readWholeFile(p);
        if (!data) return data.error();
        // sz == length(data): stored uncompressed (sqlar's convention).
        ins->bind(4, int64_t(data->size())).bindBlob(5, data->data(), data->size());
        ++summary.files;
        summary.bytes += data->size();
      } else {
        return makeError(p.string() + ": neither a file nor a folder; cannot be archived");
      }
      if (auto s = ins->run(); !s) return s;
    }
    if (ec) return makeError(folder.string() + ": cannot be listed: " + ec.message());
    return db->exec("COMMIT");
  }();
  if (!result) {
    fs::remove(tmp, ec);
    return makeError("exporting panel type '" + name + "' to " + archive_path + ": " + result.message());
  }
  fs::rename(tmp, archive_path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return makeError(archive_path + ": cannot be written: " + ec.message());
  }
  return summary;
}

Expected<ExportSummary> importPanelType(Store& store, const std::string& archive_path, const ImportOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(archive_path, ec)) return makeError(archive_path + ": no such archive file");
  auto db = Database::open(archive_path, OpenFlags::ReadOnly);
  if (!db) return db.error();
  auto ms = db->prepare("SELECT value FROM panelmark_export WHERE key = 'manifest'");
  if (!ms) return makeError(archive_path + ": not a Panelmark panel type archive (" + ms.message() + ")");
  auto row = ms->step();
  if (!row) return row.error();
  if (!*row) return makeError(archive_path + ": the archive has no manifest");
  nlohmann::json manifest = nlohmann::json::parse(ms->columnText(0), nullptr, false);
  if (manifest.is_discarded() || !manifest.contains("name") || !manifest["name"].is_string() ||
      !manifest.contains("mf_count") || !manifest["mf_count"].is_number_integer())
    return makeError(archive_path + ": the manifest is damaged (needs name and mf_count)");
  if (manifest.value("format", 0) != kArchiveFormat)
    return makeError(archive_path + ": archive format " + std::to_string(manifest.value("format", 0)) +
                     ", this panelmark reads format " + std::to_string(kArchiveFormat));
  const std::string name = manifest["name"];
  ExportSummary summary{name, 0, 0};

  auto existing = store.panelType(name);
  if (!existing) return existing.error();
  if (*existing && !options.replace)
    return makeError(store.dbPath() + ": panel type '" + name +
                     "' already exists; not overwriting it (ask for replacement explicitly, e.g. --replace)");

  // A fresh folder per import: the database switches to it in one commit, so a crash or an
  // error at any point leaves the previous folder and record in use.
  const auto stamp = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string rel_folder = "panel_types/" + folderSafe(name) + "." + std::to_string(stamp);
  const fs::path staging = fs::path(store.dir()) / "panel_types" / (".import-" + std::to_string(::getpid()) +
                                                                    "-" + std::to_string(stamp));
  const fs::path final_folder = fs::path(store.dir()) / rel_folder;
  auto cleanup = [&] { fs::remove_all(staging, ec); };

  Status staged = [&]() -> Status {
    fs::create_directories(staging, ec);
    if (ec) return makeError(staging.string() + ": cannot create: " + ec.message());
    auto st = db->prepare("SELECT name, mode, sz, data FROM sqlar ORDER BY name");
    if (!st) return st.error();
    for (;;) {
      auto r = st->step();
      if (!r) return r.error();
      if (!*r) break;
      const std::string member = st->columnText(0);
      if (member.rfind(kInitPrefix, 0) != 0 || !safeRelative(member.substr(std::strlen(kInitPrefix))))
        return makeError(archive_path + ": unsafe or unexpected member name '" + member + "'");
      const fs::path out = staging / member.substr(std::strlen(kInitPrefix));
      const auto mode = static_cast<mode_t>(st->columnInt(1));
      if (S_ISDIR(mode)) {
        fs::create_directories(out, ec);
        if (ec) return makeError(out.string() + ": cannot create: " + ec.message());
        continue;
      }
      const auto data = st->columnBlob(3);
      if (static_cast<int64_t>(data.size()) != st->columnInt(2))
        return makeError(archive_path + ": member '" + member + "' is compressed or damaged (" +
                         std::to_string(data.size()) + " bytes stored, " + std::to_string(st->columnInt(2)) +
                         " expected); only uncompressed archives are read");
      fs::create_directories(out.parent_path(), ec);
      if (auto s = writeFileSynced(out, data.data(), data.size()); !s) return s;
      ++summary.files;
      summary.bytes += data.size();
    }
    syncDir(staging);
    fs::rename(staging, final_folder, ec);
    if (ec) return makeError(final_folder.string() + ": cannot move the imported files in place: " + ec.message());
    syncDir(final_folder.parent_path());
    return {};
  }();
  if (!staged) {
    cleanup();
    return makeError("importing " + archive_path + ": " + staged.message() + " (the store is unchanged)");
  }

  Status committed = [&]() -> Status {
    auto tx = Transaction::begin(store.database());
    if (!tx) return tx.error();
    PanelTypeRecord p;
    p.name = name;
    p.init_folder = rel_folder;
    p.mf_count = manifest["mf_count"].get<int>();
    p.options_json = manifest.contains("options") ? manifest["options"].dump() : "{}";
    if (auto id = store.upsertPanelType(p); !id) return id.error();
    if (auto s = store.addAudit("panel_type.import", "panel_type " + name,
                                nlohmann::json{{"archive", fs::absolute(archive_path).string()},
                                               {"replaced", existing->has_value()},
                                               {"files", summary.files}}.dump());
        !s)
      return s;
    return tx->commit();
  }();
  if (!committed) {
    fs::remove_all(final_folder, ec);
    return makeError("importing " + archive_path + ": " + committed.message() + " (the store is unchanged)");
  }
  // The replaced folder is garbage now, but only remove what an import created.
  if (*existing) {
    const std::string old = (*existing)->init_folder;
    if (old.rfind("panel_types/", 0) == 0 && old != rel_folder) fs::remove_all(store.resolve(old), ec);
  }
  return summary;
}

}  // namespace pm::db
