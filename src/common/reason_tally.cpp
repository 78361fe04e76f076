#include "ballplate/common/reason_tally.hpp"

#include <cctype>
#include <cstdlib>
#include <limits>

namespace ballplate {
namespace {

bool isDigit(char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
}

// Where the run of digits from `i` ends.
std::size_t digitsEnd(const std::string& text, std::size_t i) {
    while (i < text.size() && isDigit(text[i]))
        ++i;
    return i;
}

// `reason` split into the text between its figures (unsigned decimals) and the figures.
void split(const std::string& reason, std::vector<std::string>* words,
           std::vector<std::string>* figures) {
    std::string word;
    std::size_t i = 0;
    while (i < reason.size()) {
        if (!isDigit(reason[i])) {
            word += reason[i++];
            continue;
        }
        std::size_t end = digitsEnd(reason, i);
        if (end + 1 < reason.size() && reason[end] == '.' && isDigit(reason[end + 1]))
            end = digitsEnd(reason, end + 1);
        words->push_back(word);
        word.clear();
        figures->push_back(reason.substr(i, end - i));
        i = end;
    }
    words->push_back(word);
}

}  // namespace

void ReasonTally::add(const std::string& reason) {
    std::vector<std::string> words, figures;
    split(reason, &words, &figures);
    std::string key;
    for (const std::string& word : words)
        key += word + '\x1f';  // a separator no reason holds
    Entry& entry = entries_[key];
    if (entry.count == 0) {
        constexpr double kNone = std::numeric_limits<double>::infinity();
        entry.words = words;
        entry.figures.assign(figures.size(), Figure{kNone, -kNone, {}, {}});
    }
    for (std::size_t k = 0; k < figures.size(); ++k) {
        Figure& figure = entry.figures[k];
        const double value = std::strtod(figures[k].c_str(), nullptr);
        if (value < figure.low) {
            figure.low = value;
            figure.lowText = figures[k];
        }
        if (value > figure.high) {
            figure.high = value;
            figure.highText = figures[k];
        }
    }
    ++entry.count;
    ++total_;
}

std::string ReasonTally::summary() const {
    std::string out;
    for (const auto& [key, entry] : entries_) {
        if (!out.empty())
            out += "; ";
        for (std::size_t k = 0; k < entry.words.size(); ++k) {
            out += entry.words[k];
            if (k < entry.figures.size()) {
                const Figure& figure = entry.figures[k];
                out += figure.lowText;
                if (figure.highText != figure.lowText) {
                    out += "–";
                    out += figure.highText;
                }
            }
        }
        out += ' ';
        out += std::to_string(entry.count);
    }
    return out;
}

}  // namespace ballplate
