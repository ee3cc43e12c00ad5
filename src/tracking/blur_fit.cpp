#include "tracking/blur_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace arfluid::tracking {

namespace {

constexpr int kTexelsPerCell = 16;

Eigen::Matrix3d exp_rot(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

// Parameters: [dp, dtheta, dv, dw] (0-11), gain (12), offset (13).
constexpr int kN = 14, kGain = 12, kOffset = 13;
using VectorNd = Eigen::Matrix<double, kN, 1>;
using MatrixNd = Eigen::Matrix<double, kN, kN>;

// What one rendering of the model over the patch gives, per used pixel.
struct Rendered {
  std::vector<float> image;  // the pixel's grey level
  std::vector<float> s;      // the model's mean texture value over the exposure (0 ink .. 1 paper)
  std::vector<std::array<float, 12>> d;  // d s / d[dp, dtheta, dv, dw]
};

struct Normal {
  MatrixNd H = MatrixNd::Zero();
  VectorNd g = VectorNd::Zero();
  double cost = 0;  // Huber
  int n = 0;
  double mean_cost() const { return n > 0 ? cost / n : std::numeric_limits<double>::infinity(); }
};

Normal accumulate(const Rendered& r, double alpha, double beta, double sigma) {
  Normal out;
  const double c = 1.345 * sigma;
  const size_t n = r.s.size();
  for (size_t i = 0; i < n; ++i) {
    const double res = r.image[i] - (alpha * r.s[i] + beta);
    const double a = std::abs(res);
    const double w = a <= c ? 1.0 : c / a;
    out.cost += a <= c ? 0.5 * res * res : c * a - 0.5 * c * c;
    VectorNd J;
    for (int k = 0; k < 12; ++k) J[k] = alpha * r.d[i][k];
    J[kGain] = r.s[i];
    J[kOffset] = 1.0;
    out.H.selfadjointView<Eigen::Lower>().rankUpdate(J, w);
    out.g += (w * res) * J;
  }
  out.H = out.H.selfadjointView<Eigen::Lower>();
  out.n = static_cast<int>(n);
  return out;
}

double robust_sigma(const Rendered& r, double alpha, double beta) {
  std::vector<float> a(r.s.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = std::abs(r.image[i] - static_cast<float>(alpha * r.s[i] + beta));
  if (a.empty()) return 1.0;
  std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
  return std::max(1.4826 * a[a.size() / 2], 0.5);
}

}  // namespace

BlurFitter::BlurFitter(const capture::CameraCalibration& calib, const capture::MarkerLayout& layout,
                       BlurFitParams params)
    : params_(params) {
  cx_ = calib.camera_matrix(0, 2), cy_ = calib.camera_matrix(1, 2);
  fx_ = calib.camera_matrix(0, 0), fy_ = calib.camera_matrix(1, 1);
  image_size_ = {calib.image_width, calib.image_height};
  camera_matrix_ = calib.camera_matrix;
  distortion_ = calib.distortion;
  distorted_ = std::any_of(distortion_.begin(), distortion_.end(), [](double k) { return k != 0; });
  for (int scale = 1; scale <= 8; scale *= 2) {
    Level l;
    l.scale = scale;
    if (distorted_) {
      const int w = image_size_.width / scale, h = image_size_.height / scale;
      std::vector<cv::Point2f> px;
      px.reserve(static_cast<size_t>(w) * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          px.emplace_back((x + 0.5f) * scale - 0.5f, (y + 0.5f) * scale - 0.5f);
      std::vector<cv::Point2f> rays;
      cv::undistortPoints(px, rays, camera_matrix_, distortion_);
      l.ray_x.create(h, w, CV_32F);
      l.ray_y.create(h, w, CV_32F);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          l.ray_x.at<float>(y, x) = rays[static_cast<size_t>(y) * w + x].x;
          l.ray_y.at<float>(y, x) = rays[static_cast<size_t>(y) * w + x].y;
        }
    }
    levels_.push_back(std::move(l));
  }

  // The marker as drawn (black border, bits), one quiet-zone cell of paper,
  // and paper beyond for the smoothing.
  const int cells = layout.dictionary->markerSize + 2;
  cv::Mat marker;
  cv::aruco::drawMarker(layout.dictionary, layout.tool.id, cells * kTexelsPerCell, marker, 1);
  const int quiet = static_cast<int>(std::lround(params_.quiet_zone_cells * kTexelsPerCell));
  const int pad = 2 * kTexelsPerCell;
  origin_ = quiet + pad;
  size_ = cells * kTexelsPerCell + 2 * origin_;
  marker_length_ = layout.tool.marker_length;
  texel_m_ = marker_length_ / (cells * kTexelsPerCell);
  half_domain_m_ = 0.5 * marker_length_ + quiet * texel_m_;
  cv::Mat base(size_, size_, CV_32F, cv::Scalar(1.0f));
  marker.convertTo(base(cv::Rect(origin_, origin_, marker.cols, marker.rows)), CV_32F, 1.0 / 255.0);
  for (double sigma = 0.5; sigma <= 16.0 + 1e-9; sigma *= std::sqrt(2.0)) {
    cv::Mat t;
    cv::GaussianBlur(base, t, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
    Texture tex;
    tex.sigma_texels = sigma;
    tex.texels.resize(static_cast<size_t>(size_) * size_);
    for (int y = 0; y < size_; ++y)
      for (int x = 0; x < size_; ++x) {
        Texel& e = tex.texels[static_cast<size_t>(y) * size_ + x];
        e.t = t.at<float>(y, x);
        e.gx = 0.5f * (t.at<float>(y, std::min(x + 1, size_ - 1)) - t.at<float>(y, std::max(x - 1, 0)));
        e.gy = 0.5f * (t.at<float>(std::min(y + 1, size_ - 1), x) - t.at<float>(std::max(y - 1, 0), x));
      }
    textures_.push_back(std::move(tex));
  }
}

const BlurFitter::Texture& BlurFitter::texture_for(double sigma_texels) const {
  const Texture* best = &textures_.front();
  for (const Texture& t : textures_)
    if (std::abs(std::log(t.sigma_texels / sigma_texels)) < std::abs(std::log(best->sigma_texels / sigma_texels))) best = &t;
  return *best;
}

const BlurFitter::Level& BlurFitter::level(int scale) const {
  for (const Level& l : levels_)
    if (l.scale == scale) return l;
  return levels_.back();
}

Eigen::Vector3d BlurFitter::seed_velocity(const cv::Mat& grey, const Pose& T_camera_tool, double exposure_s,
                                          double smear_share) const {
  const Eigen::Vector3d c = T_camera_tool.translation();
  if (!(c.z() > 0.02) || exposure_s <= 0 || grey.type() != CV_8UC1) return Eigen::Vector3d::Zero();
  const double side_px = fx_ * marker_length_ / c.z();
  std::vector<cv::Point2f> px;
  cv::projectPoints(std::vector<cv::Point3f>{{static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())}},
                    cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix_, distortion_, px);
  const int half = static_cast<int>(std::ceil(0.8 * side_px));
  const cv::Rect roi = cv::Rect(static_cast<int>(px[0].x) - half, static_cast<int>(px[0].y) - half, 2 * half, 2 * half) &
                       cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 8 || roi.height < 8) return Eigen::Vector3d::Zero();
  cv::Mat small, gx, gy;
  cv::resize(grey(roi), small, cv::Size(roi.width / 2, roi.height / 2), 0, 0, cv::INTER_AREA);
  cv::Sobel(small, gx, CV_32F, 1, 0);
  cv::Sobel(small, gy, CV_32F, 0, 1);
  const double jxx = gx.dot(gx), jxy = gx.dot(gy), jyy = gy.dot(gy);
  if (!(jxx + jyy > 0)) return Eigen::Vector3d::Zero();
  // The weaker eigenvector of [jxx jxy; jxy jyy].
  const double angle = 0.5 * std::atan2(2 * jxy, jxx - jyy) + 0.5 * M_PI;
  const double speed = smear_share * side_px / exposure_s * c.z() / fx_;
  return speed * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
}

BlurFitResult BlurFitter::fit(const cv::Mat& grey, const Pose& T_camera_tool, const Eigen::Vector3d& v_start,
                              const Eigen::Vector3d& w_start, double exposure_s) const {
  BlurFitResult out;
  const Eigen::Vector3d v0 = v_start, w0 = w_start;
  Eigen::Vector3d v = v_start, w = w_start;
  Eigen::Matrix3d R = T_camera_tool.linear();
  Eigen::Vector3d p = T_camera_tool.translation();
  if (!(p.z() > 0.02) || grey.type() != CV_8UC1) return out;
  const double side_px = fx_ * marker_length_ / p.z();
  auto coarsest = [&](double min_px) {
    int s = 1;
    while (s < 8 && side_px / (2 * s) >= min_px) s *= 2;
    return s;
  };
  const int fine = coarsest(params_.fine_marker_px), coarse = coarsest(params_.coarse_marker_px);
  const double hd = half_domain_m_;
  const std::vector<cv::Point3f> domain = {{static_cast<float>(-hd), static_cast<float>(hd), 0},
                                           {static_cast<float>(hd), static_cast<float>(hd), 0},
                                           {static_cast<float>(hd), static_cast<float>(-hd), 0},
                                           {static_cast<float>(-hd), static_cast<float>(-hd), 0}};
  // Weights of the velocities' prior (camera frame: x, y across the image, z along the line of sight).
  auto prior_v = [&](double sg) {
    const double a = params_.motion_prior_speed, z = params_.motion_prior_depth_speed;
    return Eigen::Vector3d(sg * sg / (a * a), sg * sg / (a * a), sg * sg / (z * z));
  };
  auto prior_w = [&](double sg) {
    const double a = params_.motion_prior_tilt_rate, z = params_.motion_prior_turn;
    return Eigen::Vector3d(sg * sg / (a * a), sg * sg / (a * a), sg * sg / (z * z));
  };
  double alpha = 0, beta = 0, sigma = 10;
  bool photometric = false;
  Rendered last;
  Normal last_normal;
  std::vector<double> level_scales;
  // The search for a start: on the level above the coarse one (when the marker is still a few pixels a cell there).
  const int search_scale = params_.search_cells > 0 && coarse < 8 && side_px / (2 * coarse) >= 12 ? 2 * coarse : coarse;
  const bool separate_search = params_.search_cells > 0 && search_scale != coarse;
  if (separate_search) level_scales.push_back(search_scale);
  if (coarse != fine) level_scales.push_back(coarse);
  level_scales.push_back(fine);
  const size_t first_gn = separate_search ? 1 : 0;
  const double cell_m = texel_m_ * kTexelsPerCell;

  for (size_t li = 0; li < level_scales.size(); ++li) {
    const int S = static_cast<int>(level_scales[li]);
    const Level& lev = level(S);
    // Sub-exposures: the corners' image motion over the exposure, at this level.
    auto corner_px = [&](const Eigen::Matrix3d& Rk, const Eigen::Vector3d& pk, std::vector<cv::Point2f>& px) {
      std::vector<cv::Point3f> cam;
      for (const cv::Point3f& c : domain) {
        const Eigen::Vector3d P = Rk * Eigen::Vector3d(c.x, c.y, 0) + pk;
        cam.emplace_back(static_cast<float>(P.x()), static_cast<float>(P.y()), static_cast<float>(P.z()));
      }
      cv::projectPoints(cam, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera_matrix_, distortion_, px);
    };
    const double h = 0.5 * exposure_s;
    std::vector<cv::Point2f> a_px, b_px, m_px;
    corner_px(exp_rot(-h * w) * R, p - h * v, a_px);
    corner_px(exp_rot(h * w) * R, p + h * v, b_px);
    corner_px(R, p, m_px);
    double motion = 0;
    for (int i = 0; i < 4; ++i) motion = std::max(motion, static_cast<double>(cv::norm(b_px[i] - a_px[i])));
    const double spacing = li + 1 == level_scales.size() && level_scales.size() > first_gn + 1 ? params_.fine_sample_spacing_px
                                                                                              : params_.sample_spacing_px;
    const int K = std::clamp(static_cast<int>(std::ceil(motion / S / spacing)), 1, params_.max_samples);
    // The patch: every sub-exposure's domain (the ends and the middle bound it), on this level's grid.
    std::vector<cv::Point2f> all = a_px;
    all.insert(all.end(), b_px.begin(), b_px.end());
    all.insert(all.end(), m_px.begin(), m_px.end());
    cv::Rect2f box;
    {
      float lx = all[0].x, ly = all[0].y, hx = lx, hy = ly;
      for (const cv::Point2f& q : all) lx = std::min(lx, q.x), ly = std::min(ly, q.y), hx = std::max(hx, q.x), hy = std::max(hy, q.y);
      if (!std::isfinite(lx) || !std::isfinite(ly) || !std::isfinite(hx) || !std::isfinite(hy)) return out;
      box = cv::Rect2f(lx, ly, hx - lx, hy - ly);
    }
    const bool searching = li == 0 && params_.search_cells > 0;
    if (searching) {
      const float grow = static_cast<float>(params_.search_cells * params_.search_step_cells * cell_m * fx_ / p.z());
      box = cv::Rect2f(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow);
    }
    if (!(box.width < 4 * side_px + 100 && box.height < 4 * side_px + 100)) return out;  // a pose gone astray
    const int lw = image_size_.width / S, lh = image_size_.height / S;
    const int x0 = std::clamp(static_cast<int>(std::floor(box.x / S)) - 1, 0, lw);
    const int y0 = std::clamp(static_cast<int>(std::floor(box.y / S)) - 1, 0, lh);
    const int x1 = std::clamp(static_cast<int>(std::ceil((box.x + box.width) / S)) + 2, 0, lw);
    const int y1 = std::clamp(static_cast<int>(std::ceil((box.y + box.height) / S)) + 2, 0, lh);
    if (x1 - x0 < 4 || y1 - y0 < 4) return out;
    cv::Mat roi_f, patch;
    grey(cv::Rect(x0 * S, y0 * S, (x1 - x0) * S, (y1 - y0) * S)).convertTo(roi_f, CV_32F);
    if (S > 1)
      cv::resize(roi_f, patch, cv::Size(x1 - x0, y1 - y0), 0, 0, cv::INTER_AREA);
    else
      patch = roi_f;
    // Sub-exposures `spacing` pixels apart render a smear as that many
    // copies; a Gaussian of half the spacing over both model and pixels hides it.
    const double extra_px = K > 1 ? 0.5 * spacing : 0.0;
    if (extra_px > 0.3) cv::GaussianBlur(patch, patch, cv::Size(), extra_px, extra_px, cv::BORDER_REPLICATE);
    // Rays of the patch's pixels.
    const int pw = x1 - x0, ph = y1 - y0;
    std::vector<float> rx(static_cast<size_t>(pw) * ph), ry(rx.size());
    for (int y = 0; y < ph; ++y)
      for (int x = 0; x < pw; ++x) {
        const size_t i = static_cast<size_t>(y) * pw + x;
        if (lev.ray_x.empty()) {
          rx[i] = static_cast<float>(((x0 + x + 0.5) * S - 0.5 - cx_) / fx_);
          ry[i] = static_cast<float>(((y0 + y + 0.5) * S - 0.5 - cy_) / fy_);
        } else {
          rx[i] = lev.ray_x.at<float>(y0 + y, x0 + x);
          ry[i] = lev.ray_y.at<float>(y0 + y, x0 + x);
        }
      }
    // The model's smoothing: this level's pixel (a box of S full pixels, each itself a box) in texels.
    const double texels_per_px = p.z() / fx_ / texel_m_;
    const double extra_sigma = K > 1 && 0.5 * spacing > 0.3 ? 0.5 * spacing * S : 0.0;  // full pixels
    const Texture& tex = texture_for(std::sqrt((S * S + 1.0) / 12.0 + extra_sigma * extra_sigma) * texels_per_px);

    // The pixels used on this level: chosen at the level's starting pose (every
    // sub-exposure's ray inside the marker and its quiet zone), then kept, so
    // that costs compare; later poses see paper beyond the domain.
    std::vector<int> used;
    const bool checkerboard = params_.fine_checkerboard && li + 1 == level_scales.size() && li > first_gn;
    auto render = [&](const Eigen::Matrix3d& Rm, const Eigen::Vector3d& pm, const Eigen::Vector3d& vm,
                      const Eigen::Vector3d& wm, Rendered& r, bool derivatives = true) {
      const bool select = used.empty();
      // Per sub-exposure, in single precision: the inverse homography (plane
      // to normalised image), the marker's axes and origin, its time.
      struct Sample {
        float h[9];
        float r0x, r0y, r0z, r1x, r1y, r1z, px, py, pz, tau;
      };
      std::vector<Sample> samples(K);
      for (int k = 0; k < K; ++k) {
        const double tau = ((k + 0.5) / K - 0.5) * exposure_s;
        const Eigen::Matrix3d Rk = exp_rot(tau * wm) * Rm;
        const Eigen::Vector3d pk = pm + tau * vm;
        Eigen::Matrix3d H;
        H.col(0) = Rk.col(0), H.col(1) = Rk.col(1), H.col(2) = pk;
        const Eigen::Matrix3d Hinv = H.inverse();
        Sample& s = samples[k];
        for (int e = 0; e < 9; ++e) s.h[e] = static_cast<float>(Hinv(e / 3, e % 3));
        s.r0x = static_cast<float>(Rk(0, 0)), s.r0y = static_cast<float>(Rk(1, 0)), s.r0z = static_cast<float>(Rk(2, 0));
        s.r1x = static_cast<float>(Rk(0, 1)), s.r1y = static_cast<float>(Rk(1, 1)), s.r1z = static_cast<float>(Rk(2, 1));
        s.px = static_cast<float>(pk.x()), s.py = static_cast<float>(pk.y()), s.pz = static_cast<float>(pk.z());
        s.tau = static_cast<float>(tau);
      }
      r.image.clear(), r.s.clear(), r.d.clear();
      std::vector<int> used_now;
      const float inv_texel = static_cast<float>(1.0 / texel_m_);
      const float half_l = static_cast<float>(0.5 * marker_length_);
      const float shift = static_cast<float>(origin_) - 0.5f;
      const float hdf = static_cast<float>(hd);
      const float invK = 1.0f / static_cast<float>(K);
      const float hi = static_cast<float>(size_) - 2.001f;
      const int count = select ? pw * ph : static_cast<int>(used.size());
      const Texel* texels = tex.texels.data();
      for (int j = 0; j < count; ++j) {
        // The fine level uses every other pixel (a checkerboard): neighbours
        // there carry nearly the same information.
        if (select && checkerboard && ((j % pw) + (j / pw)) % 2) continue;
        const size_t i = select ? static_cast<size_t>(j) : static_cast<size_t>(used[j]);
        const float ux = rx[i], uy = ry[i];
        float sum = 0;
        float d[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
        bool ok = true;
        for (int k = 0; k < K; ++k) {
          const Sample& s = samples[k];
          const float hx = s.h[0] * ux + s.h[1] * uy + s.h[2];
          const float hy = s.h[3] * ux + s.h[4] * uy + s.h[5];
          const float hz = s.h[6] * ux + s.h[7] * uy + s.h[8];
          if (!(hz > 1e-9f)) {
            ok = false;
            break;
          }
          const float z = 1.0f / hz;
          const float mx = hx * z, my = hy * z;
          if (select && (std::abs(mx) > hdf || std::abs(my) > hdf)) {
            ok = false;
            break;
          }
          const float cf = std::clamp((mx + half_l) * inv_texel + shift, 0.0f, hi);
          const float rf = std::clamp((half_l - my) * inv_texel + shift, 0.0f, hi);
          const int c0 = static_cast<int>(cf), r0 = static_cast<int>(rf);
          const float fc = cf - c0, fr = rf - r0;
          const Texel* t00 = texels + static_cast<size_t>(r0) * size_ + c0;
          const Texel* t10 = t00 + size_;
          const float w00 = (1 - fc) * (1 - fr), w01 = fc * (1 - fr), w10 = (1 - fc) * fr, w11 = fc * fr;
          sum += w00 * t00[0].t + w01 * t00[1].t + w10 * t10[0].t + w11 * t10[1].t;
          if (!derivatives) continue;
          const float gx = w00 * t00[0].gx + w01 * t00[1].gx + w10 * t10[0].gx + w11 * t10[1].gx;
          const float gy = w00 * t00[0].gy + w01 * t00[1].gy + w10 * t10[0].gy + w11 * t10[1].gy;
          const float gmx = gx * inv_texel, gmy = -gy * inv_texel;
          // A' = [r0 r1] seen through the projection's Jacobian (times z).
          const float A00 = s.r0x - ux * s.r0z, A01 = s.r1x - ux * s.r1z;
          const float A10 = s.r0y - uy * s.r0z, A11 = s.r1y - uy * s.r1z;
          const float det = A00 * A11 - A01 * A10;
          if (std::abs(det) < 1e-9f) {
            ok = false;
            break;
          }
          const float inv_det = 1.0f / det;
          const float g0 = (gmx * A11 - gmy * A10) * inv_det, g1 = (-gmx * A01 + gmy * A00) * inv_det;
          const float gz = -g0 * ux - g1 * uy;
          // a = R_k [m, 0] = P - p_k, P = z (ux, uy, 1).
          const float ax = ux * z - s.px, ay = uy * z - s.py, az = z - s.pz;
          const float cx = g1 * az - gz * ay, cy = gz * ax - g0 * az, cz = g0 * ay - g1 * ax;
          d[0] -= g0, d[1] -= g1, d[2] -= gz;
          d[3] += cx, d[4] += cy, d[5] += cz;
          // The sub-exposure at tau moves by tau dv and turns by tau dw.
          d[6] -= s.tau * g0, d[7] -= s.tau * g1, d[8] -= s.tau * gz;
          d[9] += s.tau * cx, d[10] += s.tau * cy, d[11] += s.tau * cz;
        }
        if (!ok) {
          if (select) continue;
          // Degenerate geometry for a kept pixel: it counts as paper, unexplained.
          sum = static_cast<float>(K), std::fill(d, d + 12, 0.0f);
        }
        if (select) used_now.push_back(static_cast<int>(i));
        r.image.push_back(patch.at<float>(static_cast<int>(i) / pw, static_cast<int>(i) % pw));
        r.s.push_back(sum * invK);
        std::array<float, 12> dd;
        for (int k = 0; k < 12; ++k) dd[k] = d[k] * invK;
        r.d.push_back(dd);
      }
      if (select) used = std::move(used_now);
    };

    Rendered cur;
    if (searching) {
      // Starts on a grid across the image plane (camera x, y), best normalised
      // correlation first: the fit's basin is about a cell.
      auto correlation = [](const Rendered& r) {
        double ms = 0, mi = 0;
        const double n = static_cast<double>(r.s.size());
        for (size_t i = 0; i < r.s.size(); ++i) ms += r.s[i], mi += r.image[i];
        ms /= n, mi /= n;
        double c = 0, vs = 0, vi = 0;
        for (size_t i = 0; i < r.s.size(); ++i) {
          const double a = r.s[i] - ms, b = r.image[i] - mi;
          c += a * b, vs += a * a, vi += b * b;
        }
        return vs > 0 && vi > 0 ? c / std::sqrt(vs * vi) : -1.0;
      };
      const int n = params_.search_cells;
      Eigen::Vector3d best = p;
      double best_c = -2;
      for (int j = -n; j <= n; ++j)
        for (int i = -n; i <= n; ++i) {
          const Eigen::Vector3d q = p + params_.search_step_cells * cell_m * Eigen::Vector3d(i, j, 0);
          used.clear();
          Rendered r;
          render(R, q, v, w, r, false);
          if (r.s.size() < 30) continue;
          const double c = correlation(r);
          if (c > best_c) best_c = c, best = q;
        }
      p = best;
      used.clear();
    }
    render(R, p, v, w, cur);
    if (cur.s.size() < 50) return out;
    if (!photometric) {
      // Gain and offset by matching the moments of model and pixels at the
      // starting pose (least squares would give no contrast where the start
      // is off by a cell).
      double ms = 0, mi = 0, vs = 0, vi = 0;
      const double n = static_cast<double>(cur.s.size());
      for (size_t i = 0; i < cur.s.size(); ++i) ms += cur.s[i], mi += cur.image[i];
      ms /= n, mi /= n;
      for (size_t i = 0; i < cur.s.size(); ++i)
        vs += (cur.s[i] - ms) * (cur.s[i] - ms), vi += (cur.image[i] - mi) * (cur.image[i] - mi);
      if (!(vs > 1e-9)) return out;
      alpha = std::max(std::sqrt(vi / vs), params_.min_contrast);
      beta = mi - alpha * ms;
      sigma = robust_sigma(cur, alpha, beta);
      photometric = true;
    }
    Normal normal = accumulate(cur, alpha, beta, sigma);
    const int iterations = li < first_gn ? 0
                           : li + 1 < level_scales.size() || level_scales.size() == first_gn + 1 ? params_.coarse_iterations
                                                                                                : params_.fine_iterations;
    for (int it = 0; it < iterations; ++it) {
      ++out.iterations;
      MatrixNd Hd = normal.H;
      VectorNd gd = normal.g;
      // A weak prior holds the velocities near where they started (they are
      // nuisance parameters; a still marker does not fix them).
      // Motion along the line of sight and turns about the image axes barely
      // change a smear: their prior is tighter.
      const Eigen::Vector3d pv = prior_v(sigma), pw = prior_w(sigma);
      for (int k = 0; k < 3; ++k) {
        Hd(6 + k, 6 + k) += pv[k], gd[6 + k] += pv[k] * (v0[k] - v[k]);
        Hd(9 + k, 9 + k) += pw[k], gd[9 + k] += pw[k] * (w0[k] - w[k]);
      }
      // The first coarse iterations move the marker across the image only
      // (dp along x and y, gain, offset): depth and tilt are weak in a smeared
      // marker, and from a start a cell off they run away.
      const bool across_only = li == first_gn && it < params_.translation_only_iterations;
      for (int k = 2; k < 12; ++k)
        if ((across_only && k < 12) || (!params_.fit_motion && k >= 6)) {
          Hd.row(k).setZero(), Hd.col(k).setZero(), gd[k] = 0;
          Hd(k, k) = 1;
        }
      for (int k = 0; k < kN; ++k) Hd(k, k) *= 1.0 + 1e-6;
      VectorNd delta = Hd.ldlt().solve(gd);
      if (!delta.allFinite()) return out;
      // Trust region: at most max_step_m and max_step_rad per iteration.
      const double over = std::max({1.0, delta.head<3>().norm() / params_.max_step_m,
                                    delta.segment<3>(3).norm() / params_.max_step_rad});
      delta.head<6>() /= over;
      const double over_v = std::max({1.0, delta.segment<3>(6).norm() / 0.5, delta.segment<3>(9).norm() / 5.0});
      delta.segment<6>(6) /= over_v;
      auto prior_cost = [&](const Eigen::Vector3d& vv, const Eigen::Vector3d& ww) {
        return 0.5 * (pv.dot((vv - v0).cwiseAbs2()) + pw.dot((ww - w0).cwiseAbs2()));
      };
      const double cost_now = normal.mean_cost() + prior_cost(v, w) / std::max(normal.n, 1);
      double step = 1.0;
      bool accepted = false;
      for (int tries = 0; tries < 5 && !accepted; ++tries, step *= 0.5) {
        const Eigen::Matrix3d R2 = exp_rot(step * delta.segment<3>(3)) * R;
        const Eigen::Vector3d p2 = p + step * delta.head<3>();
        const Eigen::Vector3d v2 = v + step * delta.segment<3>(6), w2 = w + step * delta.segment<3>(9);
        const double alpha2 = alpha + step * delta[kGain], beta2 = beta + step * delta[kOffset];
        if (alpha2 < 0.5 * params_.min_contrast) continue;
        Rendered next;
        render(R2, p2, v2, w2, next);
        const Normal n2 = accumulate(next, alpha2, beta2, sigma);
        if (n2.mean_cost() + prior_cost(v2, w2) / std::max(n2.n, 1) <= cost_now) {
          R = R2, p = p2, v = v2, w = w2, alpha = alpha2, beta = beta2;
          cur = std::move(next);
          accepted = true;
        }
      }
      if (!accepted) break;
      sigma = robust_sigma(cur, alpha, beta);
      normal = accumulate(cur, alpha, beta, sigma);
      const double moved = (step * 2) * delta.head<3>().norm(), turned = (step * 2) * delta.segment<3>(3).norm();
      if (moved < params_.converged_m && turned < params_.converged_rad) break;
    }
    last = std::move(cur);
    last_normal = normal;
    out.samples = K;
  }

  // Verification and covariance.
  out.T_camera_tool.linear() = R;
  out.T_camera_tool.translation() = p;
  out.contrast = alpha, out.offset = beta, out.sigma = sigma;
  out.pixels = static_cast<int>(last.s.size());
  double mm = 0, mi = 0;
  for (size_t i = 0; i < last.s.size(); ++i) mm += alpha * last.s[i] + beta, mi += last.image[i];
  mm /= out.pixels, mi /= out.pixels;
  double cmi = 0, cmm = 0, cii = 0;
  int inliers = 0;
  for (size_t i = 0; i < last.s.size(); ++i) {
    const double m = alpha * last.s[i] + beta - mm, im = last.image[i] - mi;
    cmi += m * im, cmm += m * m, cii += im * im;
    inliers += std::abs(last.image[i] - (alpha * last.s[i] + beta)) < 3 * sigma;
  }
  out.ncc = cmm > 0 && cii > 0 ? cmi / std::sqrt(cmm * cii) : 0;
  out.inlier_share = static_cast<double>(inliers) / out.pixels;
  MatrixNd Hf = last_normal.H;
  {
    const Eigen::Vector3d pv = prior_v(sigma), pw = prior_w(sigma);
    for (int k = 0; k < 3; ++k) Hf(6 + k, 6 + k) += pv[k], Hf(9 + k, 9 + k) += pw[k];
  }
  const MatrixNd cov8 = Hf.inverse();
  out.covariance = params_.covariance_inflation * sigma * sigma * cov8.topLeftCorner<6, 6>();
  out.velocity = v, out.angular_velocity = w;
  const double shift = (p - T_camera_tool.translation()).norm();
  const double turn = Eigen::AngleAxisd(R * T_camera_tool.linear().transpose()).angle();
  out.verified = out.contrast >= params_.min_contrast && out.ncc >= params_.min_ncc &&
                 out.inlier_share >= params_.min_inlier_share && shift <= params_.max_shift_m &&
                 turn <= params_.max_turn_rad && out.covariance.allFinite();
  return out;
}

}  // namespace arfluid::tracking
