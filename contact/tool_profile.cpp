#include "contact/tool_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cc::contact {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

[[noreturn]] void bad(const char* field, double value, const std::string& allowed) {
  std::ostringstream s;
  s << "ToolProfileParams." << field << " = " << value << " is outside the allowed range " << allowed;
  throw std::invalid_argument(s.str());
}

void validate(const ToolProfileParams& p) {
  // the same ranges as the driver's --rake-deg / --clearance-deg; the wedge check below bounds the sum
  if (!(p.rake_deg > -45.0 && p.rake_deg < 90.0)) bad("rake_deg", p.rake_deg, "(-45, 90) deg");
  if (!(p.clearance_deg > 0.0 && p.clearance_deg <= 45.0))
    bad("clearance_deg", p.clearance_deg, "(0, 45] deg");
  const double wedge = 90.0 - p.rake_deg - p.clearance_deg;
  if (!(wedge > 5.0)) {
    std::ostringstream s;
    s << "ToolProfileParams.rake_deg/clearance_deg: wedge angle 90 - rake - clearance = " << wedge
      << " deg must be > 5 deg";
    throw std::invalid_argument(s.str());
  }
  if (!(p.rake_length > 0.0) || !std::isfinite(p.rake_length))
    bad("rake_length", p.rake_length, "(0, inf) m");
  if (!(p.flank_length > 0.0) || !std::isfinite(p.flank_length))
    bad("flank_length", p.flank_length, "(0, inf) m");
  if (!(p.arc_max_angle_deg > 0.0 && p.arc_max_angle_deg <= 45.0))
    bad("arc_max_angle_deg", p.arc_max_angle_deg, "(0, 45] deg");
  if (!(p.edge_radius >= 0.0) || !std::isfinite(p.edge_radius))
    bad("edge_radius", p.edge_radius, "[0, inf) m");
  // tangent length of the edge arc l = r / tan(beta/2) must fit on both faces
  const double l = p.edge_radius / std::tan(0.5 * wedge * kDeg);
  if (!(l < p.rake_length) || !(l < p.flank_length)) {
    std::ostringstream s;
    s << "ToolProfileParams.edge_radius = " << p.edge_radius
      << " m is too large: its tangent length r/tan(wedge/2) = " << l
      << " m must be smaller than rake_length and flank_length";
    throw std::invalid_argument(s.str());
  }
  // the rake end must lie above the flank end so that the closing edges are valid
  const double ry = p.rake_length * std::cos(p.rake_deg * kDeg);
  const double fy = p.flank_length * std::sin(p.clearance_deg * kDeg);
  if (!(ry > fy)) {
    std::ostringstream s;
    s << "ToolProfileParams.rake_length/flank_length: rake end height " << ry
      << " m must exceed flank end height " << fy << " m";
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

std::vector<Vec2> ToolProfile::build(const ToolProfileParams& p, ToolProfile& self) {
  validate(p);
  const double a = p.rake_deg * kDeg, g = p.clearance_deg * kDeg;
  const Vec2 ur{-std::sin(a), std::cos(a)};  // rake direction
  const Vec2 uf{-std::cos(g), std::sin(g)};  // flank direction
  const Vec2 F = p.flank_length * uf;        // flank end
  const Vec2 R = p.rake_length * ur;         // rake end
  self.rake_dir_ = ur;
  self.rake_n_ = {std::cos(a), std::sin(a)};
  self.flank_dir_ = uf;
  self.flank_n_ = {-std::sin(g), -std::cos(g)};
  self.edge_centre_ = {0.0, 0.0};
  self.arc_segments_ = 0;
  self.top_edge_ = -1;
  std::vector<Vec2> v;
  v.push_back(F);
  if (p.edge_radius > 0.0) {
    const double beta = (90.0 - p.rake_deg - p.clearance_deg) * kDeg;
    const double r = p.edge_radius;
    const double l = r / std::tan(0.5 * beta);              // tangent length
    const Vec2 bis = normalized(ur + uf);                   // wedge bisector
    self.edge_centre_ = (r / std::sin(0.5 * beta)) * bis;            // arc centre
    // arc from the flank normal direction to the rake normal direction, counter-clockwise
    const double phi0 = std::atan2(-std::cos(g), -std::sin(g));  // flank normal angle
    const double phi1 = a;                                        // rake normal angle
    const double sweep = phi1 - phi0;                             // = pi - beta
    const auto nseg = static_cast<std::size_t>(
        std::max(1.0, std::ceil(sweep / (p.arc_max_angle_deg * kDeg) - 1e-9)));
    v.push_back(l * uf);  // exact tangent point on the flank
    for (std::size_t j = 1; j < nseg; ++j) {
      const double phi = phi0 + sweep * static_cast<double>(j) / static_cast<double>(nseg);
      v.push_back(self.edge_centre_ + Vec2{r * std::cos(phi), r * std::sin(phi)});
    }
    v.push_back(l * ur);  // exact tangent point on the rake face
    self.arc_segments_ = nseg;
    self.rake_edge_ = nseg + 1;
  } else {
    v.push_back({0.0, 0.0});
    self.rake_edge_ = 1;
  }
  v.push_back(R);
  if (R.x > F.x) {  // top edge R -> (F.x, R.y), then a vertical back edge down to F
    v.push_back({F.x, R.y});
    self.top_edge_ = static_cast<long>(self.rake_edge_ + 1);
  }
  return v;
}

ToolProfile::ToolProfile(const ToolProfileParams& params)
    : params_(params), poly_(build(params, *this)) {}

}  // namespace cc::contact
