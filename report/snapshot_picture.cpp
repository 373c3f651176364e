#include "report/snapshot_picture.hpp"
#include "report/gnuplot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/errors.hpp"
#include "core/h5.hpp"

namespace bedwave::report {

namespace fs = std::filesystem;

std::array<double, 3> diverging_colour(double u, double umax) {
    const double s = umax > 0.0 ? std::clamp(u / umax, -1.0, 1.0) : 0.0;
    // Blue (0.23, 0.30, 0.75) - white - red (0.71, 0.02, 0.15): the ends of Moreland's
    // cool-warm map, linear through white (readable in print and for most colour vision).
    const std::array<double, 3> blue{0.23, 0.30, 0.75}, red{0.71, 0.02, 0.15};
    const auto& end = s < 0.0 ? blue : red;
    const double a = std::abs(s);
    return {1.0 + a * (end[0] - 1.0), 1.0 + a * (end[1] - 1.0), 1.0 + a * (end[2] - 1.0)};
}

SphereImage render_spheres(const std::vector<double>& pos, const std::vector<double>& colour_value,
                           double cmax, const std::array<double, 3>& box, int ppd) {
    SphereImage img;
    img.width = std::max(1, static_cast<int>(std::lround(box[0] * ppd)));
    img.height = std::max(1, static_cast<int>(std::lround(box[2] * ppd)));
    const auto npix = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height);
    img.rgb.assign(3 * npix, 255);
    std::vector<double> depth(npix, std::numeric_limits<double>::infinity());

    // Light from the viewer's upper left; viewer at y = -inf looking along +y.
    const double ln = std::sqrt(0.4 * 0.4 + 1.0 + 0.6 * 0.6);
    const double lx = -0.4 / ln, ly = -1.0 / ln, lz = 0.6 / ln;
    // Blinn-Phong half vector between the light and the view direction (0, -1, 0).
    const double hn = std::sqrt(lx * lx + (ly - 1.0) * (ly - 1.0) + lz * lz);
    const double hx = lx / hn, hy = (ly - 1.0) / hn, hz = lz / hn;

    const double r = 0.5 * ppd;  // radius in pixels
    const std::size_t n = pos.size() / 3;
    auto draw = [&](double cx, double cy, double cz, const std::array<double, 3>& base) {
        const double px = cx * ppd, pz = cz * ppd;
        const int c0 = std::max(0, static_cast<int>(std::floor(px - r)));
        const int c1 = std::min(img.width - 1, static_cast<int>(std::ceil(px + r)));
        const int r0 = std::max(0, static_cast<int>(std::floor(pz - r)));
        const int r1 = std::min(img.height - 1, static_cast<int>(std::ceil(pz + r)));
        for (int row = r0; row <= r1; ++row) {
            for (int col = c0; col <= c1; ++col) {
                const double dx = (col + 0.5 - px) / r, dz = (row + 0.5 - pz) / r;
                const double q = 1.0 - dx * dx - dz * dz;
                if (q <= 0.0) continue;
                const double h = std::sqrt(q);  // normal (dx, -h, dz): the side facing the viewer
                const double d = cy - 0.5 * h;  // depth of the surface point (diameter units)
                const auto k = static_cast<std::size_t>(row) * static_cast<std::size_t>(img.width) +
                               static_cast<std::size_t>(col);
                if (d >= depth[k]) continue;
                depth[k] = d;
                const double lambert = std::max(0.0, dx * lx - h * ly + dz * lz);
                const double spec = std::pow(std::max(0.0, dx * hx - h * hy + dz * hz), 40.0);
                for (int c = 0; c < 3; ++c) {
                    const double v =
                        base[static_cast<std::size_t>(c)] * (0.3 + 0.7 * lambert) + 0.35 * spec;
                    img.rgb[3 * k + static_cast<std::size_t>(c)] =
                        static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(v, 0.0, 1.0)));
                }
            }
        }
    };
    for (std::size_t i = 0; i < n; ++i) {
        const double x = pos[3 * i], y = pos[3 * i + 1], z = pos[3 * i + 2];
        const auto base = diverging_colour(colour_value[i], cmax);
        // Periodic copies of spheres that cut the x or z edges.
        for (double sx : {-box[0], 0.0, box[0]}) {
            if (x + sx < -0.5 || x + sx > box[0] + 0.5) continue;
            for (double sz : {-box[2], 0.0, box[2]}) {
                if (z + sz < -0.5 || z + sz > box[2] + 0.5) continue;
                draw(x + sx, y, z + sz, base);
            }
        }
    }
    return img;
}

namespace {

std::string frame_name(const H5In& in, int frame, std::string& why) {
    if (!in.exists("/frames")) {
        why = "particles.h5 has no /frames";
        return {};
    }
    auto names = in.list("/frames");
    std::sort(names.begin(), names.end());
    if (names.empty()) {
        why = "particles.h5 has no frames";
        return {};
    }
    const int idx = frame < 0 ? static_cast<int>(names.size()) - 1 : frame;
    if (idx >= static_cast<int>(names.size())) {
        why = "frame " + std::to_string(frame) + " not in particles.h5 (it has " +
              std::to_string(names.size()) + ")";
        return {};
    }
    return "/frames/" + names[static_cast<std::size_t>(idx)];
}

double quantile_abs(std::vector<double> v, double q) {
    for (auto& x : v) x = std::abs(x);
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

}  // namespace

SnapshotPictureResult draw_snapshot_picture(const std::string& run_dir, const std::string& figdir,
                                            const SnapshotPictureOptions& o) {
    SnapshotPictureResult res;
    const fs::path run(run_dir);
    const fs::path ph5 = run / "particles.h5";
    if (!fs::exists(ph5)) {
        res.note = "no particle snapshots (particles.h5; set dem.particle_snapshot_interval > 0)";
        return res;
    }
    if (!gnuplot_on_path()) {
        res.note = "gnuplot not found on PATH";
        return res;
    }
    const H5In in(ph5.string());
    const std::string g = frame_name(in, o.frame, res.note);
    if (g.empty()) return res;
    const std::array<double, 3> box{in.read_attribute_double("/", "box_x"),
                                    in.read_attribute_double("/", "box_y"),
                                    in.read_attribute_double("/", "box_z")};
    res.time = in.read_attribute_double(g, "time");
    const H5Matrix p = in.read_2d(g + "/position");
    const H5Matrix v = in.read_2d(g + "/velocity");
    res.particles = p.rows;
    std::vector<double> pos = p.data, uz(p.rows);
    for (std::size_t i = 0; i < p.rows; ++i) uz[i] = v(i, 2);

    // Profiles and the wave-frame shift from results.h5, when the run has them.
    std::vector<double> zp, phip, uzp;
    double lambda = box[2];
    const fs::path rh5 = run / "results.h5";
    if (fs::exists(rh5)) {
        const H5In r(rh5.string());
        if (r.exists("/dem/profiles/z") && r.exists("/dem/profiles/phi")) {
            zp = r.read("/dem/profiles/z");
            phip = r.read("/dem/profiles/phi");
            if (r.exists("/dem/profiles/u_z")) uzp = r.read("/dem/profiles/u_z");
            if (zp.size() > 1) lambda = zp.back() + (zp[1] - zp[0]) - zp.front();
        }
        if (!zp.empty() && r.exists("/dem/timeseries/phase_t") &&
            r.exists("/dem/timeseries/phase")) {
            const auto t = r.read("/dem/timeseries/phase_t");
            const auto th = r.read("/dem/timeseries/phase");
            std::size_t best = t.size();
            for (std::size_t i = 0; i < t.size(); ++i) {
                if (best == t.size() || std::abs(t[i] - res.time) < std::abs(t[best] - res.time)) {
                    best = i;
                }
            }
            // Only when the frame was taken during the averaging window (the phase is known).
            if (best < t.size() &&
                std::abs(t[best] - res.time) < 0.51 * (t.size() > 1 ? t[1] - t[0] : 1.0)) {
                res.shift = th[best] * lambda / (2.0 * std::numbers::pi);
            }
        }
    }
    for (std::size_t i = 0; i < p.rows; ++i) {
        double z = std::fmod(pos[3 * i + 2] + res.shift, box[2]);
        if (z < 0.0) z += box[2];
        pos[3 * i + 2] = z;
    }
    res.umax = std::max(1e-12, quantile_abs(uz, 0.98));
    // Resolution: the requested pixels per diameter, raised for short boxes so the picture
    // is about 700 pixels high (no visible pixels when gnuplot scales it), capped at 64.
    const int ppd = std::clamp(
        std::max(o.pixels_per_diameter, static_cast<int>(std::lround(700.0 / box[2]))), 8, 64);
    const SphereImage img = render_spheres(pos, uz, res.umax, box, ppd);

    fs::create_directories(figdir);
    const fs::path base = fs::path(figdir) / o.name;
    {
        std::ofstream f(base.string() + ".rgb", std::ios::binary);
        f.write(reinterpret_cast<const char*>(img.rgb.data()),
                static_cast<std::streamsize>(img.rgb.size()));
        if (!f) throw RunError("cannot write " + base.string() + ".rgb");
    }
    const bool profiles = !zp.empty();
    if (profiles) {
        std::ofstream f(base.string() + ".dat");
        const int copies = std::max(1, static_cast<int>(std::lround(box[2] / lambda)));
        f << "# z phi u_z (co-travelling profile, repeated over the box)\n";
        for (int c = 0; c < copies; ++c) {
            for (std::size_t i = 0; i < zp.size(); ++i) {
                f << zp[i] + c * lambda << ' ' << phip[i] << ' '
                  << (i < uzp.size() ? uzp[i] : std::nan("")) << '\n';
            }
        }
    }
    const double aspect = box[2] / box[0];
    const int h = 700, wimg = static_cast<int>(std::lround(h / aspect)) + 80;
    const int w = profiles ? wimg + 640 : wimg;
    auto script = [&](const std::string& term, const std::string& out) {
        std::ostringstream s;
        s << "reset\n"  // the PNG pass must not inherit the SVG pass's settings
          << "set terminal " << term << " size " << w << "," << h << "\n"
          << "set output '" << out << "'\n"
          << "set multiplot title 'snapshot t = " << res.time << ", " << res.particles
          << " particles, coloured by u_z in [-" << res.umax << ", " << res.umax << "]"
          << (res.shift != 0.0 ? " (wave frame)" : " (lab frame)") << "'\n"
          << "set size " << static_cast<double>(wimg) / w << ",0.93\nset origin 0,0\n"
          << "unset key\nset xrange [0:" << box[0] << "]\nset yrange [0:" << box[2] << "]\n"
          << "set size ratio -1\nset xlabel 'x'\nset ylabel 'z'\n"
          << "plot '" << o.name << ".rgb' binary array=(" << img.width << "," << img.height
          << ") format='%uchar%uchar%uchar' dx=" << 1.0 / ppd << " dy=" << 1.0 / ppd
          << " origin=(0,0) with rgbimage\n";
        if (profiles) {
            const double fw = 320.0 / w;
            s << "set size noratio\nset size " << fw << ",0.9\nset origin "
              << static_cast<double>(wimg) / w << ",0.05\nset xlabel 'phi'\nset ylabel 'z'\n"
              << "set xtics 0.2\nset format x '%.1f'\n"
              << "set autoscale x\nplot '" << o.name
              << ".dat' using 2:1 with lines lw 2 lc rgb '#333333'\n"
              << "set origin " << static_cast<double>(wimg) / w + fw << ",0.05\nset xlabel 'u_z'\n"
              << "unset ylabel\nset xtics autofreq\nset format x '%.2g'\nset xtics rotate by -45\n"
              << "plot '" << o.name << ".dat' using 3:1 with lines lw 2 lc rgb '#b2182b'\n";
        }
        s << "unset multiplot\n";
        return s.str();
    };
    {
        std::ofstream f(base.string() + ".gp");
        f << script("svg dynamic", o.name + ".svg");
        if (o.png) {
            f << script(gnuplot_png_terminal(), o.name + ".png");
        }
    }
    const std::string cmd =
        "cd '" + fs::path(figdir).string() + "' && gnuplot '" + o.name + ".gp' > /dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0 || !fs::exists(base.string() + ".svg")) {
        res.note = "gnuplot failed on " + base.string() + ".gp";
        return res;
    }
    res.drawn = true;
    res.note = "snapshot at t = " + std::to_string(res.time);
    return res;
}

}  // namespace bedwave::report
