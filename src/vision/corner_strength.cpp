#include "corner_strength.hpp"

#include <cmath>

namespace ballplate::vision::detail {

double cornerStrength(const cv::Mat& gray, const cv::Point2f& at, int radius) {
    const int cx = static_cast<int>(std::lround(at.x));
    const int cy = static_cast<int>(std::lround(at.y));
    if (cx - radius - 1 < 0 || cy - radius - 1 < 0 || cx + radius + 1 >= gray.cols ||
        cy + radius + 1 >= gray.rows)
        return 0.0;
    double xx = 0.0, xy = 0.0, yy = 0.0;
    for (int y = cy - radius; y <= cy + radius; ++y) {
        const std::uint8_t* above = gray.ptr<std::uint8_t>(y - 1);
        const std::uint8_t* row = gray.ptr<std::uint8_t>(y);
        const std::uint8_t* below = gray.ptr<std::uint8_t>(y + 1);
        for (int x = cx - radius; x <= cx + radius; ++x) {
            const double gx = 0.5 * (row[x + 1] - row[x - 1]);
            const double gy = 0.5 * (below[x] - above[x]);
            xx += gx * gx;
            xy += gx * gy;
            yy += gy * gy;
        }
    }
    const double n = (2.0 * radius + 1) * (2.0 * radius + 1);
    xx /= n;
    xy /= n;
    yy /= n;
    const double halfTrace = 0.5 * (xx + yy);
    const double spread = std::sqrt(0.25 * (xx - yy) * (xx - yy) + xy * xy);
    return halfTrace - spread;
}

}  // namespace ballplate::vision::detail
