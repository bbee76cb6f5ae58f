// Cameras, rays and the nerf_synthetic reader/writer.
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"
#include "workloads/scenes/scene.hpp"
#include "spikenerf_paths.hpp"

#include <gtest/gtest.h>

#include "tests/workloads/temp_dirs.hpp"
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <regex>

namespace fs = std::filesystem;
using namespace spikenerf;
using spikenerf::dataset::Camera;

namespace {

std::string temp_dir(const std::string& tag) { return spikenerf::testing::temp_dir("spikenerf_test", tag, false); }

// The error message of `f`, which must throw spikenerf::Error; "" (a test failure) otherwise.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a spikenerf::Error";
  return "";
}

// Files left in `dir` that a writer must never leave behind.
int temp_files(const std::string& dir) {
  int n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

// A small dataset, written once for the suite.
const std::string& small_dataset() {
  static const std::string dir = [] {
    const std::string d = temp_dir("small") + "/ds";
    dataset::DatasetSpec spec;
    spec.res = 16;
    spec.n_train = 3;
    spec.n_val = 2;
    spec.n_test = 2;
    spec.seed = 7;
    dataset::write_dataset(*scenes::make_scene("spheres"), d, spec);
    return d;
  }();
  return dir;
}

// Copy of the small dataset that a test may damage.
std::string damaged_copy(const std::string& tag) {
  const std::string d = temp_dir(tag);
  fs::copy(small_dataset(), d, fs::copy_options::recursive);
  return d;
}

void edit_json(const std::string& path, const std::function<void(nlohmann::json&)>& f) {
  auto j = nlohmann::json::parse(read_file(path));
  f(j);
  write_file_atomic(path, j.dump(2));
}

}  // namespace

TEST(Camera, FocalFromAngleMatchesNerfSynthetic) {
  // nerf_synthetic at 800 px: focal = 1111.111 (nerf-pytorch prints this for lego).
  EXPECT_NEAR(dataset::focal_from_angle(800, 0.6911112070083618), 1111.1110311937682, 1e-9);
  EXPECT_NEAR(dataset::focal_from_angle(100, 2 * std::atan(0.5)), 100.0, 1e-12);
  EXPECT_THROW(dataset::focal_from_angle(100, 0), Error);
  EXPECT_THROW(dataset::focal_from_angle(100, std::nan("")), Error);
}

TEST(Camera, RaysMatchHandComputedNerfPytorchConvention) {
  Camera cam;
  cam.width = 4;
  cam.height = 2;
  cam.focal = 2;
  cam.c2w.block<3, 3>(0, 0) << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // 90 degrees about z
  cam.c2w.block<3, 1>(0, 3) << 1, 2, 3;
  double o[3], d[3];
  // Pixel (0, 0): camera dir ((0-2)/2, -(0-1)/2, -1) = (-1, 0.5, -1); rotated: (-0.5, -1, -1).
  dataset::get_ray(cam, 0, 0, o, d);
  EXPECT_DOUBLE_EQ(o[0], 1);
  EXPECT_DOUBLE_EQ(o[1], 2);
  EXPECT_DOUBLE_EQ(o[2], 3);
  EXPECT_DOUBLE_EQ(d[0], -0.5);
  EXPECT_DOUBLE_EQ(d[1], -1);
  EXPECT_DOUBLE_EQ(d[2], -1);
  // Pixel (3, 1): camera dir (0.5, 0, -1); rotated: (0, 0.5, -1).
  dataset::get_ray(cam, 3, 1, o, d);
  EXPECT_DOUBLE_EQ(d[0], 0);
  EXPECT_DOUBLE_EQ(d[1], 0.5);
  EXPECT_DOUBLE_EQ(d[2], -1);
  // get_rays is row-major: p = j * W + i.
  const auto r = dataset::get_rays(cam);
  ASSERT_EQ(r.size(), 8u);
  EXPECT_FLOAT_EQ(r.d[3 * 7 + 1], 0.5f);
  EXPECT_FLOAT_EQ(r.d[3 * 0 + 0], -0.5f);
}

TEST(Camera, PosesLookAtTheOriginFromTheUpperHemisphere) {
  for (const char* split : {"train", "val", "test"}) {
    const auto poses = dataset::make_poses(split, 50, 3);
    ASSERT_EQ(poses.size(), 50u);
    for (const auto& m : poses) {
      const Eigen::Vector3d eye = m.block<3, 1>(0, 3), fwd = -m.block<3, 1>(0, 2);
      EXPECT_NEAR(eye.norm(), 4, 1e-12);
      EXPECT_GT(eye.z(), 0.34);  // above 5 degrees elevation (4 sin 5deg = 0.349)
      EXPECT_NEAR(fwd.dot(-eye.normalized()), 1, 1e-12);      // looks at the origin
      EXPECT_NEAR(m(2, 0), 0, 1e-12);                         // no roll: right vector is horizontal
      const Eigen::Matrix3d R = m.block<3, 3>(0, 0);
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_NEAR(R.determinant(), 1, 1e-12);
    }
  }
  // Seeded: same seed same poses, other seed or other split other poses.
  EXPECT_EQ(dataset::make_poses("train", 5, 3)[4], dataset::make_poses("train", 5, 3)[4]);
  EXPECT_NE(dataset::make_poses("train", 5, 3)[4], dataset::make_poses("train", 5, 4)[4]);
  EXPECT_NE(dataset::make_poses("train", 5, 3)[4], dataset::make_poses("val", 5, 3)[4]);
  // Test split is an orbit at 30 degrees.
  const auto t = dataset::make_poses("test", 8, 0);
  EXPECT_NEAR(t[2](2, 3), 4 * std::sin(M_PI / 6), 1e-12);
  EXPECT_NEAR(t[2](0, 3), 0, 1e-12);  // azimuth 90 degrees
}

TEST(Dataset, WriterProducesTheNerfSyntheticLayout) {
  const std::string& d = small_dataset();
  for (const char* split : {"train", "val", "test"}) {
    const auto j = nlohmann::json::parse(read_file(fmt::format("{}/transforms_{}.json", d, split)));
    EXPECT_DOUBLE_EQ(j.at("camera_angle_x").get<double>(), 0.6911112070083618);
    const int n = std::string(split) == "train" ? 3 : 2;
    ASSERT_EQ(j.at("frames").size(), static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) {
      const auto& f = j["frames"][static_cast<size_t>(k)];
      EXPECT_EQ(f.at("file_path").get<std::string>(), fmt::format("./{}/r_{}", split, k));
      EXPECT_TRUE(f.at("rotation").is_number());
      EXPECT_EQ(f.at("transform_matrix").size(), 4u);
      const auto img = read_image(fmt::format("{}/{}/r_{}.png", d, split, k));
      EXPECT_EQ(img.width, 16);
      EXPECT_EQ(img.height, 16);
      EXPECT_EQ(img.channels, 4);
    }
  }
  EXPECT_EQ(temp_files(fs::path(d).parent_path().string()), 0);
}

TEST(Dataset, RoundTripGivesEqualRaysAndPixels) {
  const auto scene = scenes::make_scene("spheres");
  const auto ds = dataset::load_dataset(small_dataset(), "train", 1);
  ASSERT_EQ(ds.size(), 3u);
  const auto poses = dataset::make_poses("train", 3, 7);
  for (size_t k = 0; k < ds.size(); ++k) {
    EXPECT_EQ(ds.names[k], fmt::format("./train/r_{}", k));
    // JSON keeps every double exactly, so the poses and hence the rays are bit-equal.
    EXPECT_EQ(ds.cams[k].c2w, poses[k]);
    Camera cam{16, 16, dataset::focal_from_angle(16, ds.camera_angle_x), poses[k]};
    EXPECT_DOUBLE_EQ(ds.cams[k].focal, cam.focal);
    const auto r1 = dataset::get_rays(ds.cams[k]), r2 = dataset::get_rays(cam);
    EXPECT_EQ(r1.o, r2.o);
    EXPECT_EQ(r1.d, r2.d);
    // Pixels: the ground truth composited over white, up to the 8-bit rounding of rgb and alpha.
    const Image gt = composite_over(dataset::render_ground_truth(*scene, cam), 1.f);
    ASSERT_EQ(ds.images[k].channels, 3);
    double worst = 0;
    for (size_t p = 0; p < gt.pixels.size(); ++p)
      worst = std::max(worst, std::abs(static_cast<double>(gt.pixels[p]) - ds.images[k].pixels[p]));
    EXPECT_LE(worst, 1.0 / 255) << "view " << k;
  }
}

TEST(Dataset, DownscaleUsesTheAreaFilterAndScalesFocal) {
  const auto full = dataset::load_dataset(small_dataset(), "val", 1);
  const auto half = dataset::load_dataset(small_dataset(), "val", 2);
  ASSERT_EQ(half.width(), 8);
  EXPECT_DOUBLE_EQ(half.cams[0].focal, full.cams[0].focal / 2);
  const auto& a = full.images[1];
  const float mean = (a.at(4, 6, 1) + a.at(5, 6, 1) + a.at(4, 7, 1) + a.at(5, 7, 1)) / 4;
  EXPECT_NEAR(half.images[1].at(2, 3, 1), mean, 1e-6);
}

TEST(Dataset, GenerationIsByteIdentical) {
  // Both datasets sit in one folder of this test's own, so the ".tmp." scan below sees only
  // this test's files (scanning the shared temp directory raced with other tests' cleanup).
  const std::string root = spikenerf::testing::temp_dir("spikenerf_test", "det", true);
  const std::string d1 = root + "/det1", d2 = root + "/det2";
  dataset::DatasetSpec spec;
  spec.res = 12;
  spec.n_train = 2;
  spec.n_val = 1;
  spec.n_test = 1;
  spec.seed = 11;
  spec.threads = 1;
  dataset::write_dataset(*scenes::make_scene("fog"), d1, spec);
  spec.threads = 3;  // thread count must not matter
  dataset::write_dataset(*scenes::make_scene("fog"), d2, spec);
  for (const char* f : {"transforms_train.json", "transforms_test.json", "train/r_0.png", "train/r_1.png", "val/r_0.png", "test/r_0.png"})
    EXPECT_EQ(read_file(d1 + "/" + f), read_file(d2 + "/" + f)) << f;
  spec.seed = 12;
  dataset::write_dataset(*scenes::make_scene("fog"), d2 + "/", spec);  // replaces the old dataset
  EXPECT_NE(read_file(d1 + "/train/r_0.png"), read_file(d2 + "/train/r_0.png"));
  EXPECT_EQ(temp_files(root), 0);
  EXPECT_FALSE(fs::exists(d2 + "/.tmp." + std::to_string(::getpid())));
}

TEST(Dataset, WriterRefusesToReplaceAFolderThatIsNotADataset) {
  const std::string d = temp_dir("notds");
  make_dirs(d);
  write_file_atomic(d + "/precious.txt", "keep me");
  dataset::DatasetSpec spec;
  spec.res = 4;
  spec.n_train = spec.n_val = spec.n_test = 1;
  const auto msg = error_of([&] { dataset::write_dataset(*scenes::make_scene("empty"), d, spec); });
  EXPECT_NE(msg.find("not a dataset folder"), std::string::npos) << msg;
  EXPECT_EQ(read_file(d + "/precious.txt"), "keep me");
  EXPECT_FALSE(fs::exists(d + "/transforms_train.json"));
}

// ---- Bad input: one line, naming the file and field; nothing partial.

TEST(DatasetBadInput, MissingJson) {
  const auto msg = error_of([] { dataset::load_dataset("/nonexistent/spikenerf", "train", 1); });
  EXPECT_NE(msg.find("/nonexistent/spikenerf/transforms_train.json"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(DatasetBadInput, GarbledJson) {
  const auto d = damaged_copy("garbled");
  write_file_atomic(d + "/transforms_train.json", "{\"camera_angle_x\": 0.69, \"frames\": [");
  const auto msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("transforms_train.json: not valid JSON"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(DatasetBadInput, MissingFields) {
  const auto d = damaged_copy("fields");
  const std::string js = d + "/transforms_val.json";
  edit_json(js, [](nlohmann::json& j) { j.erase("camera_angle_x"); });
  EXPECT_NE(error_of([&] { dataset::load_dataset(d, "val", 1); }).find("camera_angle_x"), std::string::npos);
  edit_json(js, [](nlohmann::json& j) {
    j["camera_angle_x"] = 0.69;
    j["frames"][1].erase("file_path");
  });
  EXPECT_NE(error_of([&] { dataset::load_dataset(d, "val", 1); }).find("frames[1].file_path"), std::string::npos);
}

TEST(DatasetBadInput, MatrixNot4x4) {
  const auto d = damaged_copy("mat");
  const std::string js = d + "/transforms_train.json";
  edit_json(js, [](nlohmann::json& j) { j["frames"][2]["transform_matrix"].erase(3); });
  auto msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("frames[2].transform_matrix: expected a 4x4 array of numbers, got 3 rows"), std::string::npos) << msg;
  edit_json(js, [](nlohmann::json& j) { j["frames"][2]["transform_matrix"] = {{1, 0, 0, 0}, {0, 1, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}; });
  msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("frames[2].transform_matrix[1]: expected a row of 4 numbers, got 3 entries"), std::string::npos) << msg;
  edit_json(js, [](nlohmann::json& j) { j["frames"][0]["transform_matrix"][1][1] = "x"; });
  msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("frames[0].transform_matrix[1][1] is string"), std::string::npos) << msg;
}

TEST(DatasetBadInput, NaNInPose) {
  const auto d = damaged_copy("nan");
  const std::string js = d + "/transforms_train.json";
  // As Python's json.dump writes it: a bare NaN token.
  std::string text = read_file(js);
  const auto pos = text.find("\"transform_matrix\"");
  const auto num = text.find_first_of("-0123456789", text.find('[', text.find('[', pos) + 1));
  const auto end = text.find_first_of(",]", num);
  text.replace(num, end - num, "NaN");
  write_file_atomic(js, text);
  const auto msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("frames[0].transform_matrix[0][0] is NaN"), std::string::npos) << msg;
  // A non-orthonormal rotation is rejected too.
  write_file_atomic(js, R"({"camera_angle_x": 0.69, "frames": [{"file_path": "./train/r_0",
      "transform_matrix": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 4], [0, 0, 0, 1]]}]})");
  EXPECT_NE(error_of([&] { dataset::load_dataset(d, "train", 1); }).find("not orthonormal"), std::string::npos);
}

TEST(DatasetBadInput, MissingImage) {
  const auto d = damaged_copy("noimg");
  fs::remove(d + "/train/r_1.png");
  const auto msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("train/r_1.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frames[1].file_path"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  // A file that is not an image at all.
  write_file_atomic(d + "/train/r_1.png", "not a png");
  EXPECT_NE(error_of([&] { dataset::load_dataset(d, "train", 1); }).find("train/r_1.png"), std::string::npos);
}

TEST(DatasetBadInput, MixedImageSizes) {
  const auto d = damaged_copy("mixed");
  write_png(d + "/train/r_2.png", Image(8, 16, 4, 0.5f));
  const auto msg = error_of([&] { dataset::load_dataset(d, "train", 1); });
  EXPECT_NE(msg.find("train/r_2.png: image is 8x16, expected 16x16"), std::string::npos) << msg;
}

TEST(DatasetBadInput, BadDownscale) {
  EXPECT_NE(error_of([] { dataset::load_dataset(small_dataset(), "train", 3); }).find("downscale 3 does not divide"),
            std::string::npos);
  EXPECT_NE(error_of([] { dataset::load_dataset(small_dataset(), "train", 0); }).find("downscale 0"), std::string::npos);
  EXPECT_NE(error_of([] { dataset::load_dataset(small_dataset(), "bogus", 1); }).find("unknown split"), std::string::npos);
}

// ---- The real lego scene (acceptance 4).

TEST(Lego, LoadsAtDownscale4WithPinholeRays) {
  const std::string dir = std::string(SPIKENERF_SOURCE_DIR) + "/../shared/data/nerf_synthetic/lego";
  if (!fs::exists(dir + "/transforms_train.json")) GTEST_SKIP() << "no " << dir << " (../shared/data absent)";
  const auto ds = dataset::load_dataset(dir, "train", 4);
  ASSERT_EQ(ds.size(), 100u);
  EXPECT_EQ(ds.width(), 100);
  EXPECT_EQ(ds.height(), 100);
  EXPECT_EQ(ds.names[0], "./train/r_0");
  // Hand-computed pinhole rays of r_0 from its JSON.
  const auto j = nlohmann::json::parse(read_file(dir + "/transforms_train.json"));
  const double f = 0.5 * 100 / std::tan(0.5 * j["camera_angle_x"].get<double>());
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j["frames"][0]["transform_matrix"][r][c].get<double>();
  for (auto [i, jj] : {std::pair<int, int>{0, 0}, {50, 50}}) {
    const Eigen::Vector3d cam_dir((i - 50) / f, -(jj - 50) / f, -1);
    const Eigen::Vector3d want = m.block<3, 3>(0, 0) * cam_dir;
    double o[3], d[3];
    dataset::get_ray(ds.cams[0], i, jj, o, d);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(d[k], want[k], 1e-12) << "pixel " << i << "," << jj;
      EXPECT_NEAR(o[k], m(k, 3), 1e-12);
    }
  }
  // The centre ray points at the object (the origin), the corner one is at its field edge.
  double o[3], d[3];
  dataset::get_ray(ds.cams[0], 50, 50, o, d);
  const Eigen::Vector3d O(o[0], o[1], o[2]), D(d[0], d[1], d[2]);
  EXPECT_LT((O - O.dot(D) / D.squaredNorm() * D).norm(), 0.5);
  // Composited over white: the corner is background, the centre is the model.
  EXPECT_NEAR(ds.images[0].at(0, 0, 0), 1.0f, 1e-6);
  EXPECT_LT(ds.images[0].at(50, 50, 0) + ds.images[0].at(50, 50, 1) + ds.images[0].at(50, 50, 2), 2.9f);
  const auto val = dataset::load_dataset(dir, "val", 4);
  EXPECT_EQ(val.size(), 100u);
}
