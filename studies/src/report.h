// Building blocks of the HTML reports (internal to studies/): self-contained pages (no network,
// pictures embedded as data URIs) with plots drawn as inline SVG.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regard/core/viewing_event.h"

namespace regard::studies::internal {

std::string Base64(std::string_view bytes);
std::string Escape(std::string_view text);  // for HTML text and attribute values

// A whole page: title, a short stylesheet, `nav` (a line of links at the top: NavLinks), the body.
std::string Page(const std::string& title, const std::string& body, const std::string& nav = "");
// The line of links a page opens with: back to the study's index (`index`, relative to the page),
// then the page's own data files, (label, path relative to the page).
std::string NavLinks(const std::string& index, const std::string& study,
                     const std::vector<std::pair<std::string, std::string>>& files);
// "1 viewer", "3 viewers".
std::string Count(std::size_t n, const std::string& singular, const std::string& plural);
// <img> of PNG bytes, `width` CSS pixels wide; square (a texture), or at the picture's own aspect.
std::string PngImage(std::string_view png, const std::string& alt, int width, bool square = true);
// Horizontal bars, one per (label, value), longest first as given; values printed with `unit`.
std::string BarChart(const std::vector<std::pair<std::string, double>>& bars, const std::string& unit);
// A histogram of `values` in bins of `bin` from 0.
std::string Histogram(const std::vector<double>& values, double bin, const std::string& unit);
// Which object was looked at when: one row per object in `rows`, a mark per fixation on it.
std::string Timeline(const std::vector<ViewingEvent>& events, Timestamp start, double duration_s,
                     const std::vector<std::string>& rows);
// A number for a table cell ("–" where NaN).
std::string Cell(double v, int digits = 3);

}  // namespace regard::studies::internal
