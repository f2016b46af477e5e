#include "batch/job_list.h"

#include <glob.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "core/config.h"
#include "core/error.h"

namespace doppel::batch {
namespace {

namespace fs = std::filesystem;

fs::path resolved(const fs::path& base, const std::string& path) {
  return (fs::path(path).is_absolute() ? fs::path(path) : base / path).lexically_normal();
}

std::string string_key(const toml::table& t, const std::string& key, const std::string& where, bool required) {
  const toml::node* n = t.get(key);
  if (!n) {
    if (required) throw InputError(where + ": no " + key);
    return {};
  }
  const auto s = n->value<std::string>();
  if (!n->is_string() || s->empty()) throw InputError(where + ": " + key + " must be a non-empty string (a path)");
  return *s;
}

std::vector<std::string> sets_key(const toml::table& t, const std::string& where) {
  std::vector<std::string> sets;
  const toml::node* n = t.get("set");
  if (!n) return sets;
  const toml::array* a = n->as_array();
  if (!a) throw InputError(where + ": set must be an array of \"key=value\" strings");
  for (const toml::node& e : *a) {
    const auto s = e.value<std::string>();
    if (!e.is_string() || s->find('=') == std::string::npos)
      throw InputError(where + ": set: every entry is a \"key=value\" string");
    sets.push_back(*s);
  }
  return sets;
}

void only_keys(const toml::table& t, std::initializer_list<const char*> keys, const std::string& where) {
  for (const auto& entry : t) {
    const std::string_view key = entry.first.str();
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; }))
      throw InputError(fmt::format("{}: unknown key '{}' (known: {})", where, key,
                                   fmt::join(std::vector<std::string>(keys.begin(), keys.end()), ", ")));
  }
}

}  // namespace

std::vector<RunJob> read_job_list(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": no such job list (or it cannot be read)");
  std::stringstream text;
  text << in.rdbuf();
  return parse_job_list(text.str(), file);
}

std::vector<RunJob> parse_job_list(std::string_view text, const fs::path& file) {
  toml::table list;
  try {
    list = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: {}", file.string(), e.source().begin.line, e.description()));
  }
  const std::string name = file.string();
  only_keys(list, {"config", "set", "job"}, name);
  const fs::path base = fs::absolute(file).parent_path();
  const std::string list_config = string_key(list, "config", name, false);
  const std::vector<std::string> list_sets = sets_key(list, name);
  const toml::array* entries = list["job"].as_array();
  if (!entries || entries->empty()) throw InputError(name + ": no [[job]] entries");
  std::vector<RunJob> jobs;
  for (size_t k = 0; k < entries->size(); ++k) {
    const std::string where = fmt::format("{}, job {}", name, k + 1);
    const toml::table* t = (*entries)[k].as_table();
    if (!t) throw InputError(where + ": each job is a [[job]] table");
    only_keys(*t, {"input", "target", "output", "config", "set"}, where);
    RunJob job;
    job.where = where;
    job.input = resolved(base, string_key(*t, "input", where, true));
    job.target = resolved(base, string_key(*t, "target", where, true));
    job.output = resolved(base, string_key(*t, "output", where, true));
    const std::string config = t->contains("config") ? string_key(*t, "config", where, true) : list_config;
    if (!config.empty()) job.config = resolved(base, config);
    job.sets = list_sets;
    for (std::string& s : sets_key(*t, where)) job.sets.push_back(std::move(s));
    jobs.push_back(std::move(job));
  }
  return jobs;
}

std::vector<RunJob> glob_jobs(const std::string& pattern, const fs::path& target, const fs::path& out_dir,
                              const std::string& extension, const fs::path& config, const std::vector<std::string>& sets) {
  glob_t found{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &found);
  std::vector<std::string> paths(found.gl_pathv, found.gl_pathv + found.gl_pathc);
  ::globfree(&found);
  if (rc == GLOB_NOMATCH || paths.empty()) throw InputError("--inputs " + pattern + ": no file matches");
  if (rc != 0) throw InputError("--inputs " + pattern + ": cannot be expanded");
  const std::string ext = extension.empty() || extension[0] == '.' ? extension : "." + extension;
  std::vector<RunJob> jobs;
  for (const std::string& p : paths) {
    if (fs::is_directory(p)) continue;
    RunJob job;
    job.where = "--inputs " + p;
    job.input = fs::absolute(p).lexically_normal();
    job.target = fs::absolute(target).lexically_normal();
    job.output = (fs::absolute(out_dir) / (job.input.stem().string() + ext)).lexically_normal();
    if (!config.empty()) job.config = fs::absolute(config).lexically_normal();
    job.sets = sets;
    jobs.push_back(std::move(job));
  }
  if (jobs.empty()) throw InputError("--inputs " + pattern + ": matches only folders");
  return jobs;
}

void check_jobs(const std::vector<RunJob>& jobs) {
  std::map<fs::path, std::string> outputs;  // -> the job writing it
  for (const RunJob& job : jobs) {
    if (!fs::is_regular_file(job.input) && !fs::is_character_file(job.input))
      throw InputError(job.where + ": input " + job.input.string() + ": no such file");
    if (!fs::exists(job.target))
      throw InputError(job.where + ": target " + job.target.string() + ": no such target (a NAME.doppel folder)");
    if (!job.config.empty() && !fs::is_regular_file(job.config))
      throw InputError(job.where + ": config " + job.config.string() + ": no such file");
    Config config = Config::defaults();
    try {
      if (!job.config.empty()) config.merge_file(job.config.string());
      for (const std::string& s : job.sets) config.set(s);
    } catch (const Error& e) {
      throw UsageError(job.where + ": " + e.what());
    }
    if (job.output.filename().empty() || job.output.filename().string()[0] == '.')
      throw UsageError(job.where + ": output " + job.output.string() +
                       ": must name a file, not starting with '.' (the partial outputs are the hidden files)");
    const auto [it, fresh] = outputs.emplace(job.output, job.where);
    if (!fresh) throw UsageError(fmt::format("{} and {} both write {}", it->second, job.where, job.output.string()));
  }
  for (const RunJob& job : jobs)
    if (const auto it = outputs.find(job.input); it != outputs.end())
      throw UsageError(fmt::format("{} writes {}, the input of {}", it->second, job.input.string(), job.where));
  for (const RunJob& job : jobs) {
    std::error_code ec;
    fs::create_directories(job.output.parent_path(), ec);
    if (!fs::is_directory(job.output.parent_path()))
      throw OutputError(job.where + ": output folder " + job.output.parent_path().string() + ": cannot be created");
  }
}

}  // namespace doppel::batch
