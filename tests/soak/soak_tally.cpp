#include "soak/soak_tally.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <sstream>

namespace toptraj::soak {
namespace {

constexpr int kMaxNotablePerStatus = 5;

void add_counts(std::map<std::string, std::int64_t>& into, const std::map<std::string, std::int64_t>& from) {
  for (const auto& [status, count] : from) into[status] += count;
}

std::int64_t sum(const std::map<std::string, std::int64_t>& counts) {
  std::int64_t total = 0;
  for (const auto& [status, count] : counts) total += count;
  return total;
}

std::string percent(std::int64_t part, std::int64_t whole) {
  if (whole == 0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3g%%", 100.0 * static_cast<double>(part) / static_cast<double>(whole));
  return text;
}

}  // namespace

void OutcomeCounts::add(const OutcomeCounts& other) {
  problems += other.problems;
  successes += other.successes;
  add_counts(fallbacks, other.fallbacks);
  add_counts(failures, other.failures);
  violations += other.violations;
  solve_seconds += other.solve_seconds;
}

void Tally::add(const Tally& other) {
  for (const auto& [method, kinds] : other.counts)
    for (const auto& [kind, counts] : kinds) this->counts[method][kind].add(counts);
  for (const NotableOutcome& outcome : other.notable) note(outcome);
}

void Tally::note(NotableOutcome outcome) {
  const auto same = std::count_if(notable.begin(), notable.end(), [&](const NotableOutcome& kept) {
    return kept.method == outcome.method && kept.outcome == outcome.outcome && status_group(kept.status) == status_group(outcome.status);
  });
  if (outcome.outcome == "violation" || same < kMaxNotablePerStatus) notable.push_back(std::move(outcome));
}

std::int64_t Tally::violations() const {
  std::int64_t total = 0;
  for (const auto& [method, kinds] : counts)
    for (const auto& [kind, counts] : kinds) total += counts.violations;
  return total;
}

std::string status_group(const std::string& status) {
  std::string grouped;
  for (std::size_t i = 0; i < status.size();) {
    const bool starts_number = std::isdigit(static_cast<unsigned char>(status[i])) ||
                               ((status[i] == '-' || status[i] == '.') && i + 1 < status.size() &&
                                std::isdigit(static_cast<unsigned char>(status[i + 1])) &&
                                (i == 0 || !std::isalnum(static_cast<unsigned char>(status[i - 1]))));
    if (!starts_number) {
      grouped += status[i++];
      continue;
    }
    ++i;
    while (i < status.size() && (std::isdigit(static_cast<unsigned char>(status[i])) || status[i] == '.' || status[i] == 'e' ||
                                 ((status[i] == '-' || status[i] == '+') && status[i - 1] == 'e')))
      ++i;
    grouped += '#';
  }
  return grouped;
}

nlohmann::json to_json(const Tally& tally) {
  nlohmann::json json;
  json["counts"] = nlohmann::json::object();
  for (const auto& [method, kinds] : tally.counts)
    for (const auto& [kind, counts] : kinds)
      json["counts"][method][kind] = {{"problems", counts.problems},   {"successes", counts.successes},
                                      {"fallbacks", counts.fallbacks}, {"failures", counts.failures},
                                      {"violations", counts.violations}, {"solve_seconds", counts.solve_seconds}};
  json["notable"] = nlohmann::json::array();
  for (const NotableOutcome& outcome : tally.notable)
    json["notable"].push_back({{"method", outcome.method}, {"kind", outcome.kind}, {"outcome", outcome.outcome},
                               {"status", outcome.status}, {"index", outcome.index}});
  return json;
}

Tally tally_from_json(const nlohmann::json& json) {
  Tally tally;
  for (const auto& [method, kinds] : json.at("counts").items())
    for (const auto& [kind, entry] : kinds.items()) {
      OutcomeCounts& counts = tally.counts[method][kind];
      counts.problems = entry.at("problems").get<std::int64_t>();
      counts.successes = entry.at("successes").get<std::int64_t>();
      counts.fallbacks = entry.at("fallbacks").get<std::map<std::string, std::int64_t>>();
      counts.failures = entry.at("failures").get<std::map<std::string, std::int64_t>>();
      counts.violations = entry.at("violations").get<std::int64_t>();
      counts.solve_seconds = entry.at("solve_seconds").get<double>();
    }
  for (const auto& entry : json.at("notable"))
    tally.notable.push_back({entry.at("method"), entry.at("kind"), entry.at("outcome"), entry.at("status"), entry.at("index")});
  return tally;
}

std::string tally_markdown(const Tally& tally) {
  std::ostringstream out;
  for (const auto& [method, kinds] : tally.counts) {
    OutcomeCounts total;
    for (const auto& [kind, counts] : kinds) total.add(counts);
    out << "### " << method << "\n\n"
        << "| kind | problems | successes | fallbacks | failures | violations | mean solve, wall clock [ms] |\n"
        << "|---|---:|---:|---:|---:|---:|---:|\n";
    auto row = [&](const std::string& name, const OutcomeCounts& counts) {
      char mean[32];
      std::snprintf(mean, sizeof mean, "%.3g", counts.problems ? 1e3 * counts.solve_seconds / static_cast<double>(counts.problems) : 0.0);
      out << "| " << name << " | " << counts.problems << " | " << counts.successes << " | " << sum(counts.fallbacks) << " ("
          << percent(sum(counts.fallbacks), counts.problems) << ") | " << sum(counts.failures) << " ("
          << percent(sum(counts.failures), counts.problems) << ") | " << counts.violations << " | " << mean << " |\n";
    };
    for (const auto& [kind, counts] : kinds) row(kind, counts);
    row("**all**", total);
    out << "\n";
    for (const auto* group : {&total.fallbacks, &total.failures}) {
      if (group->empty()) continue;
      out << (group == &total.fallbacks ? "Fallbacks" : "Failures") << " by status:\n\n";
      for (const auto& [status, count] : *group) {
        out << "- " << count << " × `" << status << "` (";
        bool first = true;
        for (const auto& [kind, counts] : kinds) {
          const auto& by_status = group == &total.fallbacks ? counts.fallbacks : counts.failures;
          if (auto found = by_status.find(status); found != by_status.end()) {
            out << (first ? "" : ", ") << kind << " " << found->second;
            first = false;
          }
        }
        out << ")\n";
      }
      out << "\n";
    }
  }
  if (!tally.notable.empty()) {
    out << "Notable problems (re-run one with `toptraj_soak --seed S --problem INDEX --methods M`):\n\n";
    for (const NotableOutcome& outcome : tally.notable)
      out << "- " << outcome.method << ", " << outcome.kind << ", problem " << outcome.index << ", " << outcome.outcome << ": `"
          << outcome.status << "`\n";
    out << "\n";
  }
  return out.str();
}

}  // namespace toptraj::soak
