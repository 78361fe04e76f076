#pragma once

#include <map>
#include <string>
#include <vector>

namespace ballplate {

/// Counts reasons by what they say, not by their figures: "in doubt by 0.8°" and "in doubt by
/// 1.2°" are one reason, told with the range its figures took ("in doubt by 0.8–1.2°").
class ReasonTally {
  public:
    /// Counts one occurrence of `reason`.
    void add(const std::string& reason);
    /// How many were counted.
    int total() const { return total_; }
    /// Each reason with its count, "reason N; reason M", in the order of their wording.
    std::string summary() const;

  private:
    struct Figure {
        double low = 0.0, high = 0.0;
        std::string lowText, highText;  // as written, so precision and units stay as said
    };
    struct Entry {
        int count = 0;
        std::vector<std::string> words;  // the text around the figures, one more than figures
        std::vector<Figure> figures;
    };
    std::map<std::string, Entry> entries_;  // by the wording with its figures taken out
    int total_ = 0;
};

}  // namespace ballplate
