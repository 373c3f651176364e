// check_report_references (report/report.hpp): the broken-reference check of a written
// report, without a browser. A plain scanner over the HTML text, not an HTML parser: the report
// writes well-formed markup itself, and what is checked is what breaks a page silently
// (dangling anchors, missing files, external loads, truncated SVG).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "report/report.hpp"

namespace bedwave::report {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Value of the attribute whose opening quote is at s[quote_at] (' or ", as gnuplot mixes
// both); end = after the closing quote.
std::string attribute_value(const std::string& s, std::size_t quote_at, std::size_t* end) {
    const char q = s[quote_at];
    const std::size_t close = s.find(q, quote_at + 1);
    *end = close == std::string::npos ? s.size() : close + 1;
    return s.substr(quote_at + 1, (close == std::string::npos ? s.size() : close) - quote_at - 1);
}

// Positions of the opening quotes of every `name=` attribute value (either quote style).
std::vector<std::size_t> attribute_quotes(const std::string& s, const std::string& name) {
    std::vector<std::size_t> out;
    for (const char* q : {"\"", "'"}) {
        const std::string pat = name + "=" + q;
        for (std::size_t at = s.find(pat); at != std::string::npos; at = s.find(pat, at + 1))
            out.push_back(at + pat.size() - 1);
    }
    return out;
}

// Name of the attribute whose value contains position `at` (the text between the blank before
// `="` and it), or "" when `at` is not inside an attribute value.
std::string attribute_name_at(const std::string& s, std::size_t at) {
    const std::size_t q1 = s.rfind("=\"", at), q2 = s.rfind("='", at);
    const std::size_t q = q1 == std::string::npos   ? q2
                          : q2 == std::string::npos ? q1
                                                    : std::max(q1, q2);
    const std::size_t tag = s.rfind('<', at);
    if (q == std::string::npos || (tag != std::string::npos && tag > q)) return {};
    // The value must still be open at `at` (no closing quote in between).
    if (s.find(s[q + 1], q + 2) < at) return {};
    std::size_t b = q;
    while (b > 0 && s[b - 1] != ' ' && s[b - 1] != '\t' && s[b - 1] != '\n' && s[b - 1] != '<') --b;
    return s.substr(b, q - b);
}

std::string unescape(std::string v) {
    const std::pair<const char*, const char*> ents[] = {
        {"&amp;", "&"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}};
    for (const auto& [e, c] : ents)
        for (std::size_t at = v.find(e); at != std::string::npos; at = v.find(e, at + 1))
            v.replace(at, std::string(e).size(), c);
    return v;
}

// XML-ish balance of one inline SVG: every start tag closed in order (self-closing allowed),
// comments, CDATA and processing instructions skipped. Returns "" or the first problem.
std::string svg_balance(const std::string& s, std::size_t begin, std::size_t end) {
    std::vector<std::string> stack;
    std::size_t i = begin;
    while (i < end) {
        const std::size_t lt = s.find('<', i);
        if (lt == std::string::npos || lt >= end) break;
        if (s.compare(lt, 4, "<!--") == 0) {
            const std::size_t c = s.find("-->", lt);
            if (c == std::string::npos) return "unterminated comment";
            i = c + 3;
            continue;
        }
        if (s.compare(lt, 9, "<![CDATA[") == 0) {
            const std::size_t c = s.find("]]>", lt);
            if (c == std::string::npos) return "unterminated CDATA";
            i = c + 3;
            continue;
        }
        // A tag ends at the first '>' outside a quoted attribute value.
        std::size_t gt = lt + 1;
        char quote = 0;  // the open quote character, 0 outside a value
        while (gt < s.size() && (quote != 0 || s[gt] != '>')) {
            if (quote == 0 && (s[gt] == '"' || s[gt] == '\'')) {
                quote = s[gt];
            } else if (s[gt] == quote) {
                quote = 0;
            }
            ++gt;
        }
        if (gt >= s.size()) return "unterminated tag at offset " + std::to_string(lt);
        const std::string tag = s.substr(lt + 1, gt - lt - 1);
        i = gt + 1;
        if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
        if (tag[0] == '/') {
            std::string name = tag.substr(1);
            name = name.substr(0, name.find_first_of(" \t\n"));
            if (stack.empty() || stack.back() != name)
                return "</" + name + "> does not close <" + (stack.empty() ? "" : stack.back()) +
                       ">";
            stack.pop_back();
            if (stack.empty()) return i == end ? std::string() : "content after </svg>";
            continue;
        }
        const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
        if (tag.back() == '/') continue;  // self-closing
        stack.push_back(name);
    }
    return stack.empty() ? std::string() : "<" + stack.back() + "> not closed";
}

}  // namespace

std::vector<std::string> check_report_references(const std::string& dir, bool png_required) {
    std::vector<std::string> problems;
    const fs::path d(dir);
    const fs::path html_path = d / "report.html";
    if (!fs::exists(html_path)) {
        problems.push_back("no report.html in " + dir);
        return problems;
    }
    const std::string h = slurp(html_path);
    // Ids of the page: each once (HTML; a repeated id makes every reference to it ambiguous,
    // and gnuplot writes the same ids into every SVG it makes).
    std::set<std::string> ids;
    std::set<std::string> repeated;
    for (std::size_t at : attribute_quotes(h, " id")) {
        std::size_t e = 0;
        const std::string id = unescape(attribute_value(h, at, &e));
        if (!ids.insert(id).second && repeated.insert(id).second)
            problems.push_back("id \"" + id + "\" repeated in the page");
    }
    // Every href (also xlink:href).
    for (std::size_t at : attribute_quotes(h, "href")) {
        std::size_t e = 0;
        const std::string v = unescape(attribute_value(h, at, &e));
        if (v.empty()) {
            problems.push_back("empty href at offset " + std::to_string(at));
        } else if (v[0] == '#') {
            if (!ids.count(v.substr(1))) problems.push_back("href \"" + v + "\": no such id");
        } else if (v.rfind("data:image/", 0) == 0) {
            // An inline image (gnuplot's SVG of an RGB image embeds it as a base64 PNG): part
            // of the page, not a load.
        } else if (v.rfind("//", 0) == 0 || v.find(':') != std::string::npos) {
            problems.push_back("external reference href \"" + v + "\"");
        } else {
            const std::string file = v.substr(0, v.find('#'));
            if (!fs::exists(d / file)) problems.push_back("href \"" + v + "\": no such file");
        }
    }
    if (h.find("src=") != std::string::npos) problems.push_back("src= attribute (external load)");
    // URLs anywhere except the SVG namespace declarations (xmlns="http://www.w3.org/...").
    for (const char* scheme : {"http://", "https://", "file:", "ftp://"}) {
        for (std::size_t at = h.find(scheme); at != std::string::npos;
             at = h.find(scheme, at + 1)) {
            // A scheme starts a word ("profile: ..." is text, not a file: URL).
            if (at > 0 && std::isalnum(static_cast<unsigned char>(h[at - 1]))) continue;
            const std::string attr = attribute_name_at(h, at);
            if (attr.rfind("xmlns", 0) == 0) continue;
            problems.push_back(std::string("external URL ") + h.substr(at, 40));
        }
    }
    // Inline SVGs: balanced and XML-ish.
    std::size_t n_open = 0, n_close = 0;
    for (std::size_t at = h.find("<svg"); at != std::string::npos; at = h.find("<svg", at + 1)) {
        ++n_open;
        const std::size_t close = h.find("</svg>", at);
        if (close == std::string::npos) {
            problems.push_back("<svg> at offset " + std::to_string(at) + " never closed");
            break;
        }
        const std::string why = svg_balance(h, at, close + 6);
        if (!why.empty())
            problems.push_back("inline SVG at offset " + std::to_string(at) + ": " + why);
    }
    for (std::size_t at = h.find("</svg>"); at != std::string::npos; at = h.find("</svg>", at + 1))
        ++n_close;
    if (n_open != n_close)
        problems.push_back(std::to_string(n_open) + " <svg> but " + std::to_string(n_close) +
                           " </svg>");
    // Figures listed in report.md.
    const fs::path md_path = d / "report.md";
    if (fs::exists(md_path)) {
        const std::string md = slurp(md_path);
        for (std::size_t at = md.find("](figures/"); at != std::string::npos;
             at = md.find("](figures/", at + 1)) {
            const std::size_t e = md.find(')', at);
            const std::string rel = md.substr(at + 2, e - at - 2);
            const fs::path svg = d / rel;
            if (svg.extension() != ".svg") {  // a table's CSV beside the figures
                if (!fs::exists(svg)) problems.push_back("file " + rel + " missing");
                continue;
            }
            if (!fs::exists(svg)) problems.push_back("figure " + rel + " missing");
            if (png_required) {
                fs::path png = svg;
                png.replace_extension(".png");
                if (!fs::exists(png)) problems.push_back("figure " + png.string() + " missing");
            }
        }
        // Markdown links to other files (sweep points) must exist too.
        for (std::size_t at = md.find("]("); at != std::string::npos; at = md.find("](", at + 1)) {
            const std::size_t e = md.find(')', at);
            const std::string rel = md.substr(at + 2, e - at - 2);
            if (rel.rfind("figures/", 0) == 0 || rel.empty() || rel[0] == '#') continue;
            if (rel.find(':') != std::string::npos) {
                problems.push_back("external link in report.md: " + rel);
            } else if (!fs::exists(d / rel)) {
                problems.push_back("report.md link " + rel + ": no such file");
            }
        }
    }
    return problems;
}

}  // namespace bedwave::report
