// Store unit tests on real database files: migrations, round trips, constraints, audit, check.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "db/run_recorder.h"
#include "db/store.h"
#include "tests/db/db_test_util.h"

namespace fs = std::filesystem;
using namespace pm::db;
using pm::db::test::ScratchDir;
using pm::db::test::syntheticFrame;

namespace {

Store openOrDie(const std::string& dir, OpenMode mode = OpenMode::Create) {
  auto s = Store::open(dir, mode, StoreOptions{.user = "tester"});
  EXPECT_TRUE(s.ok()) << (s ? "" : s.message());
  return std::move(s).value();
}

// The schema as text (tables, indexes, triggers), to compare migrated and fresh stores.
std::vector<std::string> schemaOf(Database& db) {
  auto st = db.prepare("SELECT type || ' ' || name || ': ' || COALESCE(sql, '') FROM sqlite_master ORDER BY type, name");
  EXPECT_TRUE(st.ok());
  std::vector<std::string> out;
  while (*st->step()) out.push_back(st->columnText(0));
  return out;
}

int64_t addPanelType(Store& s, const std::string& name = "door-left") {
  auto id = s.upsertPanelType({.name = name, .init_folder = "init/" + name, .mf_count = 10,
                               .options_json = R"({"n_mf":10})"});
  EXPECT_TRUE(id.ok()) << (id ? "" : id.message());
  return id.ok() ? *id : 0;
}

}  // namespace

TEST(StoreMigrations, FromAnEmptyFileToTheLatestSchema) {
  ScratchDir d;
  { std::ofstream(d / kStoreFileName); }  // 0 bytes: what a crashed "touch" or copy leaves
  ASSERT_EQ(fs::file_size(d / kStoreFileName), 0u);
  Store s = openOrDie(d.path(), OpenMode::ReadWrite);
  EXPECT_EQ(*s.database().queryInt("PRAGMA user_version"), Store::kSchemaVersion);
  EXPECT_EQ(*s.database().queryInt("PRAGMA foreign_keys"), 1);
  EXPECT_EQ(*s.database().queryInt("PRAGMA synchronous"), 2);  // FULL
  auto st = s.database().prepare("PRAGMA journal_mode");
  ASSERT_TRUE(st->step().value());
  EXPECT_EQ(st->columnText(0), "wal");
  // The migration created the default station.
  auto stations = s.listStations();
  ASSERT_TRUE(stations.ok());
  ASSERT_EQ(stations->size(), 1u);
}

TEST(StoreMigrations, FromEveryEarlierVersionKeepingTheData) {
  ScratchDir fresh_dir;
  Store fresh = openOrDie(fresh_dir.path());
  const auto fresh_schema = schemaOf(fresh.database());

  for (int from = 1; from < Store::kSchemaVersion; ++from) {
    SCOPED_TRACE("from schema version " + std::to_string(from));
    ScratchDir d;
    {
      auto db = Database::open(d / kStoreFileName, OpenFlags::ReadWriteCreate);
      ASSERT_TRUE(db.ok());
      ASSERT_TRUE(db->exec("PRAGMA foreign_keys = ON").ok());
      ASSERT_TRUE(migrate(*db, from).ok());
      ASSERT_EQ(*db->queryInt("PRAGMA user_version"), from);
      // Data as the older panelmark wrote it (only columns that existed at version 1).
      ASSERT_TRUE(db->exec("INSERT INTO panel_types(name, init_folder, mf_count, options_json, created_at, updated_at) "
                           "VALUES('fender', 'init/fender', 8, '{}', '2026-01-01T00:00:00Z', '2026-01-01T00:00:00Z');"
                           "INSERT INTO runs(panel_type_id, source_dataset, started_at, status, summary_json) "
                           "VALUES(1, 'ds1', '2026-01-02T00:00:00Z', 'completed', '{\"frames\":5}');").ok());
      auto ins = db->prepare("INSERT INTO frames(run_id, frame_index, t, state, mf_left, mf_right, mf_3d, motion, pose) "
                             "VALUES(1, ?, ?, ?, ?, ?, ?, ?, ?)");
      ASSERT_TRUE(ins.ok());
      for (int i = 0; i < 5; ++i) {
        const FrameRecord f = syntheticFrame(1, i, 8);
        ins->reset();
        ins->bind(1, f.index).bind(2, f.t).bind(3, f.state).bindDoubles(4, f.mf_left).bindDoubles(5, f.mf_right)
            .bindDoubles(6, f.mf_3d).bindDoubles(7, f.motion.data(), 12).bindDoubles(8, f.pose.data(), 12);
        ASSERT_TRUE(ins->run().ok());
      }
    }
    Store s = openOrDie(d.path(), OpenMode::ReadWrite);
    EXPECT_EQ(*s.database().queryInt("PRAGMA user_version"), Store::kSchemaVersion);
    EXPECT_EQ(schemaOf(s.database()), fresh_schema);
    auto pt = s.panelType("fender");
    ASSERT_TRUE(pt.ok() && pt->has_value());
    EXPECT_EQ((*pt)->mf_count, 8);
    auto frames = s.frames(1);
    ASSERT_TRUE(frames.ok());
    ASSERT_EQ(frames->size(), 5u);
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(pm::db::test::sameFrame((*frames)[i], syntheticFrame(1, i, 8)));
    // v3 back-fills the per-run frame count, then triggers keep it.
    EXPECT_EQ(*s.database().queryInt("SELECT frame_count FROM runs WHERE id = 1"), 5);
    ASSERT_TRUE(s.appendFrames({syntheticFrame(1, 5, 8)}).ok());
    EXPECT_EQ(*s.database().queryInt("SELECT frame_count FROM runs WHERE id = 1"), 6);
    auto problems = s.check();
    ASSERT_TRUE(problems.ok());
    // Only the missing init folder (the test did not create it) may be reported.
    ASSERT_EQ(problems->size(), 1u);
    EXPECT_NE((*problems)[0].find("init/fender"), std::string::npos);
  }
}

TEST(StoreMigrations, RefusesANewerSchemaAndForeignDatabasesWithoutTouchingThem) {
  ScratchDir d;
  { Store s = openOrDie(d.path()); ASSERT_TRUE(s.database().exec("PRAGMA user_version = 99").ok()); }
  const auto before = pm::db::test::fileBytes(d / kStoreFileName);
  auto s = Store::open(d.path(), OpenMode::ReadWrite);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("99"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(d / kStoreFileName), std::string::npos) << s.message();
  EXPECT_EQ(pm::db::test::fileBytes(d / kStoreFileName), before);

  ScratchDir other;
  {
    auto db = Database::open(other / kStoreFileName, OpenFlags::ReadWriteCreate);
    ASSERT_TRUE(db->exec("CREATE TABLE invoices(id INTEGER PRIMARY KEY, amount REAL); INSERT INTO invoices VALUES(1, 2.5)").ok());
  }
  const auto other_before = pm::db::test::fileBytes(other / kStoreFileName);
  auto o = Store::open(other.path(), OpenMode::Create);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find("not a Panelmark store"), std::string::npos) << o.message();
  EXPECT_EQ(pm::db::test::fileBytes(other / kStoreFileName), other_before);
}

TEST(StoreRecords, EveryRecordTypeRoundTrips) {
  ScratchDir d;
  int64_t station = 0, cal_stereo = 0, cal_hand = 0, pt = 0, run = 0, defect = 0, mark = 0;
  {
    Store s = openOrDie(d.path());
    station = *s.addStation({.name = "line-3", .description = "body shop, cell 3"});
    cal_stereo = *s.addCalibration({.station_id = station, .kind = kCalibStereo, .file = "calib/rig.yaml",
                                    .metrics_json = R"({"rms_px":0.21})", .active = true});
    cal_hand = *s.addCalibration({.kind = kCalibHandEye, .file = "/abs/hand_eye.yaml", .created_by = "alice",
                                  .created_at = "2026-03-04T05:06:07.000Z"});
    pt = addPanelType(s);
    run = *s.beginRun({.panel_type_id = pt, .calibration_ids = {cal_stereo, cal_hand}, .source_dataset = "sim/ds7"});
    std::vector<FrameRecord> frames;
    for (int i = 0; i < 20; ++i) frames.push_back(syntheticFrame(run, i));
    frames[3].mf_left[4] = std::numeric_limits<double>::quiet_NaN();  // a lost MF
    frames[4].mf_3d.clear();                                           // no 3D at all
    ASSERT_TRUE(s.appendFrames(frames, {{.run_id = run, .frame_index = 3, .kind = "replenish", .view = "L", .mf = 2,
                                         .detail = "from MF 5"},
                                        {.run_id = run, .kind = "error", .detail = "run-level"}}).ok());
    DefectRecord dr{.run_id = run, .label = "D-17", .points = {0, 0, 1, 0.01, 0, 1, 0, 0.01, 1.001},
                    .contact = {0, 0, 1}, .normal = {0, 0, -1}, .triangles = {0, 1, 2}};
    defect = *s.addDefect(dr);
    mark = *s.addMark({.run_id = run, .defect_id = defect, .t = 4.5, .target = {0.1, 0.2, 0.3},
                       .tcp_pose = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0.1, 0.2, 0.1}, .error_m = 0.0021});
    ASSERT_TRUE(s.addMark({.run_id = run, .t = 5.0}).ok());
    ASSERT_TRUE(s.finishRun(run, kRunCompleted, R"({"frames":20,"rmse_mm":1.5})").ok());
  }
  // A second connection (a new process would see the same): everything reads back equal.
  Store s = openOrDie(d.path(), OpenMode::ReadOnly);
  auto stations = *s.listStations();
  ASSERT_EQ(stations.size(), 2u);
  EXPECT_EQ(stations[1].name, "line-3");
  EXPECT_EQ(stations[1].description, "body shop, cell 3");
  EXPECT_FALSE(stations[1].created_at.empty());

  auto c1 = *s.calibration(cal_stereo);
  EXPECT_EQ(c1.station_id, station);
  EXPECT_EQ(c1.kind, kCalibStereo);
  EXPECT_EQ(c1.file, "calib/rig.yaml");
  EXPECT_EQ(c1.metrics_json, R"({"rms_px":0.21})");
  EXPECT_TRUE(c1.active);
  EXPECT_EQ(c1.created_by, "tester");
  auto c2 = *s.calibration(cal_hand);
  EXPECT_EQ(c2.station_id, stations[0].id);  // 0 = the first station
  EXPECT_FALSE(c2.active);
  EXPECT_EQ(c2.created_by, "alice");
  EXPECT_EQ(c2.created_at, "2026-03-04T05:06:07.000Z");
  EXPECT_EQ(s.resolve(c1.file), d / "calib/rig.yaml");
  EXPECT_EQ(s.resolve(c2.file), "/abs/hand_eye.yaml");

  auto p = **s.panelType("door-left");
  EXPECT_EQ(p.id, pt);
  EXPECT_EQ(p.init_folder, "init/door-left");
  EXPECT_EQ(p.mf_count, 10);
  EXPECT_EQ(p.options_json, R"({"n_mf":10})");
  EXPECT_EQ(s.panelType(pt)->name, "door-left");

  auto r = *s.run(run);
  EXPECT_EQ(r.panel_type_id, pt);
  EXPECT_EQ(r.calibration_ids, (std::vector<int64_t>{cal_stereo, cal_hand}));
  EXPECT_EQ(r.source_dataset, "sim/ds7");
  EXPECT_EQ(r.status, kRunCompleted);
  EXPECT_EQ(r.summary_json, R"({"frames":20,"rmse_mm":1.5})");
  EXPECT_FALSE(r.ended_at.empty());
  EXPECT_LE(r.started_at, r.ended_at);

  auto frames = *s.frames(run);
  ASSERT_EQ(frames.size(), 20u);
  for (int i = 0; i < 20; ++i) {
    FrameRecord want = syntheticFrame(run, i);
    if (i == 3) {
      EXPECT_TRUE(std::isnan(frames[3].mf_left[4]));
      frames[3].mf_left[4] = want.mf_left[4];
    }
    if (i == 4) want.mf_3d.clear();
    EXPECT_TRUE(pm::db::test::sameFrame(frames[i], want)) << "frame " << i;
  }
  auto events = *s.events(run);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].frame_index, 3);
  EXPECT_EQ(events[0].kind, "replenish");
  EXPECT_EQ(events[0].view, "L");
  EXPECT_EQ(events[0].mf, 2);
  EXPECT_EQ(events[0].detail, "from MF 5");
  EXPECT_FALSE(events[1].frame_index.has_value());
  EXPECT_FALSE(events[1].mf.has_value());

  auto defects = *s.defects(run);
  ASSERT_EQ(defects.size(), 1u);
  EXPECT_EQ(defects[0].id, defect);
  EXPECT_EQ(defects[0].label, "D-17");
  EXPECT_EQ(defects[0].points, (std::vector<double>{0, 0, 1, 0.01, 0, 1, 0, 0.01, 1.001}));
  EXPECT_EQ(defects[0].normal, (std::array<double, 3>{0, 0, -1}));
  EXPECT_EQ(defects[0].triangles, (std::vector<int32_t>{0, 1, 2}));

  auto marks = *s.marks(run);
  ASSERT_EQ(marks.size(), 2u);
  EXPECT_EQ(marks[0].id, mark);
  EXPECT_EQ(marks[0].defect_id, defect);
  EXPECT_EQ(marks[0].target, (std::array<double, 3>{0.1, 0.2, 0.3}));
  EXPECT_EQ(marks[0].tcp_pose[9], 0.1);
  EXPECT_EQ(marks[0].error_m, 0.0021);
  EXPECT_FALSE(marks[1].defect_id.has_value());
  EXPECT_FALSE(marks[1].error_m.has_value());

  // Audit: one row per configuration change, with who and when.
  auto audit = *s.audit();
  std::map<std::string, int> by_action;
  for (const auto& a : audit) {
    ++by_action[a.action];
    EXPECT_EQ(a.who, "tester");
    EXPECT_FALSE(a.at.empty());
  }
  EXPECT_EQ(by_action["station.add"], 1);
  EXPECT_EQ(by_action["calibration.add"], 2);
  EXPECT_EQ(by_action["panel_type.upsert"], 1);
}

TEST(StoreConstraints, ForeignKeysAreEnforcedAndBatchesAreAllOrNothing) {
  ScratchDir d;
  Store s = openOrDie(d.path());
  auto bad_run = s.beginRun({.panel_type_id = 999});
  ASSERT_FALSE(bad_run.ok());
  EXPECT_NE(bad_run.message().find("FOREIGN KEY"), std::string::npos) << bad_run.message();
  EXPECT_NE(bad_run.message().find(s.dbPath()), std::string::npos) << bad_run.message();
  EXPECT_EQ(s.listRuns()->size(), 0u);

  const int64_t pt = addPanelType(s);
  EXPECT_FALSE(s.beginRun({.panel_type_id = pt, .calibration_ids = {12345}}).ok());  // unknown calibration
  EXPECT_EQ(s.listRuns()->size(), 0u);  // the run row was rolled back with its link
  const int64_t run = *s.beginRun({.panel_type_id = pt});

  // A batch whose last frame refers to a missing run stores nothing.
  std::vector<FrameRecord> batch = {syntheticFrame(run, 0), syntheticFrame(run, 1), syntheticFrame(777, 2)};
  auto st = s.appendFrames(batch);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("run 777 frame 2"), std::string::npos) << st.message();
  EXPECT_EQ(*s.frameCount(run), 0);
  // Duplicated frame index in a run.
  ASSERT_TRUE(s.appendFrames({syntheticFrame(run, 0)}).ok());
  EXPECT_FALSE(s.appendFrames({syntheticFrame(run, 0)}).ok());
  EXPECT_FALSE(s.appendFrames({}, {{.run_id = 555, .kind = "error"}}).ok());
  EXPECT_FALSE(s.addMark({.run_id = run, .defect_id = 4242}).ok());
  EXPECT_FALSE(s.addDefect({.run_id = 31337}).ok());
  EXPECT_FALSE(s.addDefect({.run_id = run, .points = {0, 0, 0}, .triangles = {0, 0, 1}}).ok());  // index 1 of 1 point
  // A panel type in use cannot disappear under its runs.
  auto del = s.database().exec("DELETE FROM panel_types WHERE id = " + std::to_string(pt));
  EXPECT_FALSE(del.ok());
  EXPECT_TRUE(s.panelType("door-left")->has_value());
  // Deleting a run takes its frames with it (ON DELETE CASCADE), and the count trigger agrees.
  ASSERT_TRUE(s.database().exec("DELETE FROM runs WHERE id = " + std::to_string(run)).ok());
  EXPECT_EQ(*s.database().queryInt("SELECT count(*) FROM frames"), 0);
  // Malformed JSON never reaches the file.
  EXPECT_FALSE(s.upsertPanelType({.name = "x", .options_json = "{not json"}).ok());
  EXPECT_FALSE(s.panelType("x")->has_value());
}

TEST(StoreCalibrations, ActivationIsAtomicAndAudited) {
  ScratchDir d;
  Store s = openOrDie(d.path());
  const int64_t a = *s.addCalibration({.kind = kCalibStereo, .file = "a.yaml", .active = true});
  const int64_t b = *s.addCalibration({.kind = kCalibStereo, .file = "b.yaml"});
  const int64_t h = *s.addCalibration({.kind = kCalibHandEye, .file = "h.yaml", .active = true});
  EXPECT_EQ((*s.activeCalibration(kCalibStereo))->id, a);

  // Wrong kind, unknown id: refused, and the previous calibration stays active.
  auto wrong = s.setActiveCalibration(kCalibStereo, h);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("hand_eye"), std::string::npos) << wrong.message();
  EXPECT_FALSE(s.setActiveCalibration(kCalibStereo, 999).ok());
  EXPECT_EQ((*s.activeCalibration(kCalibStereo))->id, a);
  EXPECT_EQ((*s.activeCalibration(kCalibHandEye))->id, h);

  // A failure inside the transaction (here: the audit insert, forced by a trigger) keeps A.
  ASSERT_TRUE(s.database().exec("CREATE TEMP TRIGGER fail_audit BEFORE INSERT ON audit "
                                "BEGIN SELECT RAISE(ABORT, 'simulated failure'); END").ok());
  EXPECT_FALSE(s.setActiveCalibration(kCalibStereo, b).ok());
  EXPECT_EQ((*s.activeCalibration(kCalibStereo))->id, a);
  ASSERT_TRUE(s.database().exec("DROP TRIGGER fail_audit").ok());

  ASSERT_TRUE(s.setActiveCalibration(kCalibStereo, b).ok());
  EXPECT_EQ((*s.activeCalibration(kCalibStereo))->id, b);
  EXPECT_FALSE(s.calibration(a)->active);
  EXPECT_EQ((*s.activeCalibration(kCalibHandEye))->id, h);  // other kinds untouched
  EXPECT_FALSE(s.activeCalibration("sls")->has_value());
  // The schema itself refuses two active calibrations of one kind.
  EXPECT_FALSE(s.database().exec("UPDATE calibrations SET active = 1 WHERE kind = 'stereo'").ok());

  auto audit = *s.audit(1);
  ASSERT_EQ(audit.size(), 1u);
  EXPECT_EQ(audit[0].action, "calibration.activate");
  EXPECT_EQ(audit[0].object, "calibration " + std::to_string(b));
  EXPECT_NE(audit[0].detail.find("\"previous\":" + std::to_string(a)), std::string::npos) << audit[0].detail;
}

TEST(StoreCheck, ReportsDamageAndMissingFiles) {
  ScratchDir d;
  Store s = openOrDie(d.path());
  fs::create_directories(d / "init/door-left");
  { std::ofstream(d / "rig.yaml") << "x"; }
  addPanelType(s);
  ASSERT_TRUE(s.addCalibration({.kind = kCalibStereo, .file = "rig.yaml", .active = true}).ok());
  EXPECT_TRUE(s.check()->empty());

  ASSERT_TRUE(s.addCalibration({.kind = kCalibSls, .file = "gone.yaml"}).ok());
  addPanelType(s, "fender");
  auto problems = *s.check();
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_NE(problems[0].find(d / "gone.yaml"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find(d / "init/fender"), std::string::npos) << problems[1];
}

TEST(StoreRuns, ListingIsNewestFirstAndFiltersByPanelType) {
  ScratchDir d;
  Store s = openOrDie(d.path());
  const int64_t a = addPanelType(s, "a"), b = addPanelType(s, "b");
  for (int i = 0; i < 6; ++i)
    ASSERT_TRUE(s.beginRun({.panel_type_id = i % 2 ? b : a,
                            .started_at = "2026-01-0" + std::to_string(i + 1) + "T00:00:00Z"}).ok());
  auto all = *s.listRuns();
  ASSERT_EQ(all.size(), 6u);
  for (size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i - 1].started_at, all[i].started_at);
  auto only_b = *s.listRuns({.panel_type_id = b, .limit = 2});
  ASSERT_EQ(only_b.size(), 2u);
  EXPECT_EQ(only_b[0].started_at, "2026-01-06T00:00:00Z");
  EXPECT_EQ(only_b[1].panel_type_id, b);
  EXPECT_FALSE(s.finishRun(4242, kRunCompleted, "{}").ok());
  EXPECT_FALSE(s.finishRun(all[0].id, "exploded", "{}").ok());  // status outside the CHECK list
}

TEST(RunRecorder, RecordsEveryFrameAndEventInOrder) {
  ScratchDir d;
  int64_t run = 0;
  {
    Store s = openOrDie(d.path());
    run = *s.beginRun({.panel_type_id = addPanelType(s)});
  }
  std::vector<int64_t> committed;
  RecorderOptions o{.flush_interval_ms = 20, .batch_frames = 32};
  o.on_commit = [&](const std::vector<int64_t>& idx) { committed.insert(committed.end(), idx.begin(), idx.end()); };
  auto rec = RunRecorder::open(d.path(), run, o);
  ASSERT_TRUE(rec.ok()) << rec.message();
  for (int i = 0; i < 500; ++i)
    ASSERT_TRUE((*rec)->add(syntheticFrame(0, i), {{.kind = "detection", .view = "R", .mf = i % 10}}).ok());
  ASSERT_TRUE((*rec)->flush().ok());
  EXPECT_EQ((*rec)->committedFrames(), 500);
  // A reader sees everything flushed while the recorder is still open.
  {
    Store reader = openOrDie(d.path(), OpenMode::ReadOnly);
    EXPECT_EQ(*reader.frameCount(run), 500);
  }
  ASSERT_TRUE((*rec)->close().ok());
  EXPECT_FALSE((*rec)->add(syntheticFrame(0, 501)).ok());  // closed
  ASSERT_EQ(committed.size(), 500u);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(committed[i], i);

  Store s = openOrDie(d.path(), OpenMode::ReadOnly);
  auto frames = *s.frames(run);
  ASSERT_EQ(frames.size(), 500u);
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(pm::db::test::sameFrame(frames[i], syntheticFrame(run, i)));
  auto events = *s.events(run);
  ASSERT_EQ(events.size(), 500u);
  EXPECT_EQ(events[123].frame_index, 123);  // defaults to its frame
  EXPECT_EQ(events[123].mf, 3);
}

TEST(RunRecorder, AFailedCommitIsReportedNotSwallowed) {
  ScratchDir d;
  int64_t run = 0;
  {
    Store s = openOrDie(d.path());
    run = *s.beginRun({.panel_type_id = addPanelType(s)});
    ASSERT_TRUE(s.appendFrames({syntheticFrame(run, 7)}).ok());  // frame 7 exists already
  }
  // Commits only on flush(), so that the batches are known: {0..3}, then {4..9}.
  auto rec = RunRecorder::open(d.path(), run, {.flush_interval_ms = 100000, .batch_frames = 1000});
  ASSERT_TRUE(rec.ok());
  for (int i = 0; i < 4; ++i) ASSERT_TRUE((*rec)->add(syntheticFrame(run, i)).ok());
  ASSERT_TRUE((*rec)->flush().ok());
  for (int i = 4; i < 10; ++i) (void)(*rec)->add(syntheticFrame(run, i));  // 7 collides
  auto f = (*rec)->flush();
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.message().find("not stored"), std::string::npos) << f.message();
  EXPECT_NE(f.message().find("UNIQUE"), std::string::npos) << f.message();
  EXPECT_FALSE((*rec)->add(syntheticFrame(run, 20)).ok());
  EXPECT_FALSE((*rec)->close().ok());
  Store s = openOrDie(d.path(), OpenMode::ReadOnly);
  EXPECT_EQ(*s.frameCount(run), 5);  // 0..3 and the old 7; the failed batch left nothing

  auto missing = RunRecorder::open(d.path(), 999);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("999"), std::string::npos);
}
