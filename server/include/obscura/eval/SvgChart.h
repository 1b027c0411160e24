#pragma once
// Minimal SVG charts for the evaluation report: a scatter with labelled
// points and a marked Pareto front, and a multi-series line chart.
#include <string>
#include <vector>

namespace obscura {

struct ChartPoint {
    double x = 0, y = 0;
    std::string label;
};

struct ChartSeries {
    std::string name;
    std::vector<ChartPoint> points;
};

// Indices of the points no other point beats in both x and y (lower is better).
std::vector<std::size_t> paretoFront(const std::vector<ChartPoint>& points);

std::string scatterChartSvg(const std::string& title, const std::string& xLabel,
                            const std::string& yLabel, const std::vector<ChartPoint>& points,
                            bool markPareto);

std::string lineChartSvg(const std::string& title, const std::string& xLabel,
                         const std::string& yLabel, const std::vector<ChartSeries>& series);

}  // namespace obscura
