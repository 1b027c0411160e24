#include "obscura/eval/SvgChart.h"

#include "obscura/eval/TextUtil.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace obscura {
namespace {

constexpr double WIDTH = 640, HEIGHT = 400, LEFT = 70, RIGHT = 20, TOP = 40, BOTTOM = 50;
const char* const COLOURS[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                               "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

struct Axes {
    double x0, x1, y0, y1;
    double px(double x) const { return LEFT + (x - x0) / (x1 - x0) * (WIDTH - LEFT - RIGHT); }
    double py(double y) const {
        return HEIGHT - BOTTOM - (y - y0) / (y1 - y0) * (HEIGHT - TOP - BOTTOM);
    }
};

Axes fitAxes(const std::vector<ChartPoint>& points) {
    Axes a{0, 1, 0, 1};
    if (points.empty()) return a;
    a.x0 = a.x1 = points[0].x;
    a.y0 = a.y1 = points[0].y;
    for (const ChartPoint& p : points) {
        a.x0 = std::min(a.x0, p.x);
        a.x1 = std::max(a.x1, p.x);
        a.y0 = std::min(a.y0, p.y);
        a.y1 = std::max(a.y1, p.y);
    }
    // Start both axes at zero (times and errors are non-negative) and pad.
    a.x0 = std::min(0.0, a.x0);
    a.y0 = std::min(0.0, a.y0);
    a.x1 = a.x1 > a.x0 ? a.x1 * 1.1 : a.x0 + 1.0;
    a.y1 = a.y1 > a.y0 ? a.y1 * 1.1 : a.y0 + 1.0;
    return a;
}

std::string frame(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                  const Axes& a) {
    char buf[512];
    std::string s;
    std::snprintf(buf, sizeof buf,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                  "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%%\" "
                  "height=\"100%%\" fill=\"white\"/>\n",
                  WIDTH, HEIGHT);
    s += buf;
    s += "<text x=\"" + std::to_string(WIDTH / 2) +
         "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" + escapeMarkup(title) + "</text>\n";
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n"
                  "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n",
                  LEFT, HEIGHT - BOTTOM, WIDTH - RIGHT, HEIGHT - BOTTOM, LEFT, TOP, LEFT,
                  HEIGHT - BOTTOM);
    s += buf;
    for (int i = 0; i <= 4; ++i) {
        const double xv = a.x0 + (a.x1 - a.x0) * i / 4.0, yv = a.y0 + (a.y1 - a.y0) * i / 4.0;
        std::snprintf(buf, sizeof buf,
                      "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%.3g</text>\n"
                      "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%.3g</text>\n",
                      a.px(xv), HEIGHT - BOTTOM + 16, xv, LEFT - 6, a.py(yv) + 4, yv);
        s += buf;
    }
    s += "<text x=\"" + std::to_string(WIDTH / 2) + "\" y=\"" + std::to_string(HEIGHT - 12) +
         "\" text-anchor=\"middle\">" + escapeMarkup(xLabel) + "</text>\n";
    s += "<text transform=\"translate(16," + std::to_string(HEIGHT / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + escapeMarkup(yLabel) + "</text>\n";
    return s;
}

}  // namespace

std::vector<std::size_t> paretoFront(const std::vector<ChartPoint>& points) {
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return points[a].x < points[b].x ||
               (points[a].x == points[b].x && points[a].y < points[b].y);
    });
    std::vector<std::size_t> front;
    double best = INFINITY;
    for (std::size_t i : order)
        if (points[i].y < best) {
            front.push_back(i);
            best = points[i].y;
        }
    return front;
}

std::string scatterChartSvg(const std::string& title, const std::string& xLabel,
                            const std::string& yLabel, const std::vector<ChartPoint>& points,
                            bool markPareto) {
    const Axes a = fitAxes(points);
    std::string s = frame(title, xLabel, yLabel, a);
    char buf[512];
    if (markPareto) {
        const auto front = paretoFront(points);
        std::string path;
        for (std::size_t i : front) {
            std::snprintf(buf, sizeof buf, "%.1f,%.1f ", a.px(points[i].x), a.py(points[i].y));
            path += buf;
        }
        s += "<polyline points=\"" + path +
             "\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>\n";
        for (std::size_t i : front) {
            std::snprintf(
                buf, sizeof buf,
                "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"8\" fill=\"none\" stroke=\"#999\"/>\n",
                a.px(points[i].x), a.py(points[i].y));
            s += buf;
        }
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        // Labels near the right edge go to the left of their point.
        const bool flip = a.px(points[i].x) > WIDTH - 160;
        std::snprintf(buf, sizeof buf,
                      "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"4\" fill=\"%s\"/>\n<text x=\"%.1f\" "
                      "y=\"%.1f\" font-size=\"10\" text-anchor=\"%s\">",
                      a.px(points[i].x), a.py(points[i].y), COLOURS[i % 10],
                      a.px(points[i].x) + (flip ? -6 : 6), a.py(points[i].y) - 6,
                      flip ? "end" : "start");
        s += buf;
        s += escapeMarkup(points[i].label) + "</text>\n";
    }
    if (markPareto)
        s += "<text x=\"" + std::to_string(WIDTH - RIGHT) + "\" y=\"" + std::to_string(TOP) +
             "\" text-anchor=\"end\" fill=\"#777\">dashed, ringed: Pareto front</text>\n";
    return s + "</svg>\n";
}

std::string lineChartSvg(const std::string& title, const std::string& xLabel,
                         const std::string& yLabel, const std::vector<ChartSeries>& series) {
    std::vector<ChartPoint> all;
    for (const ChartSeries& sr : series) all.insert(all.end(), sr.points.begin(), sr.points.end());
    const Axes a = fitAxes(all);
    std::string s = frame(title, xLabel, yLabel, a);
    char buf[256];
    for (std::size_t k = 0; k < series.size(); ++k) {
        std::string path;
        for (const ChartPoint& p : series[k].points) {
            std::snprintf(buf, sizeof buf, "%.1f,%.1f ", a.px(p.x), a.py(p.y));
            path += buf;
        }
        s += "<polyline points=\"" + path + "\" fill=\"none\" stroke=\"" + COLOURS[k % 10] +
             "\" stroke-width=\"2\"/>\n";
        std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" fill=\"%s\">", LEFT + 10,
                      TOP + 14.0 * static_cast<double>(k + 1), COLOURS[k % 10]);
        s += buf;
        s += escapeMarkup(series[k].name) + "</text>\n";
    }
    return s + "</svg>\n";
}

}  // namespace obscura
