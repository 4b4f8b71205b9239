// `roasweep schema`: the settings and result-column tables as Markdown — the reference
// docs/schema.md is this command's output (a test compares them), so the documentation of
// every key, unit, range, default and result quantity cannot drift from the code.
#include <algorithm>
#include <iostream>

#include "engine/error.h"
#include "engine/text.h"
#include "models/registry.h"
#include "sweeps/cli/commands.h"
#include "sweeps/run/cell.h"
#include "sweeps/schema/results_schema.h"

namespace roasweep {

namespace {

std::string cell(std::string s) {
  for (char& c : s)
    if (c == '|') c = '/';
  return s;
}

std::string range_cell(const Setting& s) {
  switch (s.kind) {
    case SettingKind::real:
    case SettingKind::integer: return s.range.text("");
    case SettingKind::tuning: return s.range.text("") + " or optimize";
    case SettingKind::boolean: return "true, false";
    case SettingKind::choice: return join(s.choices);
    case SettingKind::text: return s.is_path ? "path" : "text";
    case SettingKind::numbers:
      return (s.count > 0 ? std::to_string(s.count) : std::string("a list of")) + " numbers in " + s.range.text("");
  }
  return "";
}

void print_states(const ModelSpec& spec, std::ostream& os) {
  os << "| state | unit (SI) | shown in | also accepted | meaning |\n| --- | --- | --- | --- | --- |\n";
  for (const StateSpec& s : spec.states) {
    std::vector<std::string> also;
    for (const std::string& a : s.aliases) also.push_back("`" + a + "`");
    os << "| `" << s.name << "` | " << s.unit << " | " << milli_unit(s.unit) << " | " << join(also) << " | "
       << cell(s.meaning) << " |\n";
  }
}

void print_status(std::ostream& os) {
  os << "| bit | flag | exit | meaning |\n| --- | --- | --- | --- |\n";
  for (const StatusBitInfo& b : status_bits())
    os << "| " << b.bit << " | `" << b.name << "` | " << (b.fails ? "1" : "0 (1 with --fail-on)") << " | "
       << cell(b.meaning) << " |\n";
}

void print_settings(const ModelSpec& spec, std::ostream& os) {
  os << "| section | key | unit | allowed | default | also accepted | meaning |\n"
        "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const Setting& s : settings_for(spec)) {
    std::vector<std::string> also;
    if (s.qualified_key() != s.name) also.push_back("`" + s.qualified_key() + "`");
    for (const std::string& a : s.aliases)
      if (a != s.qualified_key()) also.push_back("`" + a + "`");
    os << "| " << s.section << " | `" << s.name << "`" << (s.sweepable ? " (axis)" : "") << " | "
       << (s.unit.empty() ? "" : s.unit) << " | " << cell(range_cell(s)) << " | " << cell(s.default_text)
       << " | " << join(also) << " | " << cell(s.help) << (s.analyses.empty() ? "" : " (analysis " + join(s.analyses, ", ") + ")")
       << (s.sweep_only ? "; run only" : s.simulate ? "" : "; not simulate") << " |\n";
  }
}

const char* type_text(ColumnType t) {
  switch (t) {
    case ColumnType::real: return "float64";
    case ColumnType::integer: return "int64";
    case ColumnType::flag: return "int8 0/1";
    case ColumnType::tristate: return "int8 1/0/-1";
    case ColumnType::enumeration: return "int8 enum";
    case ColumnType::bits: return "int32 bits";
    case ColumnType::text: return "string";
    case ColumnType::numbers: return "list";
  }
  return "";
}

std::string views_text(const ResultColumn& c) {
  std::vector<std::string> v;
  if (c.views & kViewFile) v.push_back("HDF5 /" + c.group + "/" + c.name);
  if (c.views & kViewJson) v.push_back("JSON " + (c.json_group.empty() ? "" : c.json_group + ".") + c.key());
  if ((c.views & kViewText) && !c.label.empty()) v.push_back("text");
  return join(v, ", ");
}

std::string tolerance_text(const ResultColumn& c) {
  if (!(c.views & kViewFile)) return "";
  if (c.regress_ignore) return "ignored";
  if (c.regress_abs == 0 && c.regress_rel == 0) return "exact";
  std::string s;
  if (c.regress_abs > 0) s = "abs " + fmt_num(c.regress_abs * c.display_per_si, "%g") + " " + c.shown_unit();
  if (c.regress_rel > 0) s += (s.empty() ? "" : ", ") + std::string("rel ") + fmt_num(c.regress_rel, "%g");
  return s;
}

ResultSchema default_schema(const ModelSpec& spec) {
  return result_schema(spec, default_settings(spec));
}

// The keys of `roa --json` (README's table is this output).
void print_json_keys(const ModelSpec& spec, std::ostream& os) {
  os << "| key | shown in | meaning |\n| --- | --- | --- |\n";
  for (const ResultColumn& c : default_schema(spec).columns) {
    if (!(c.views & kViewJson)) continue;
    os << "| `" << (c.json_group.empty() ? "" : c.json_group + ".") << c.key() << "` | " << c.shown_unit() << " | "
       << cell(c.description) << " |\n";
  }
}

// The exit status of every command (README's and docs/failures.md's table is this output).
void print_exit(std::ostream& os) {
  std::vector<std::string> fail, info;
  for (const StatusBitInfo& b : status_bits()) (b.fails ? fail : info).push_back("`" + std::string(b.name) + "`");
  os << "| exit | meaning |\n| --- | --- |\n"
     << "| 0 | completed: every point has a valid result; flags that qualify it (" << join(info)
     << ") are information in the results, not failures |\n"
     << "| 1 | results written, but some point has no valid result (" << join(fail)
     << ": `roasweep info` lists them with CVODE's message), or carries a flag named by `--fail-on FLAG,...` "
        "(`roa`, `slice`, `run`; `any`: every flag); `simulate`: the run ended in `solver_failure`; `regress`: "
        "drift |\n"
     << "| 2 | bad input (flag, config, data file, output path, a setting that does not apply to the command or "
        "analysis, work estimated above `max_simulations`) or, for `info`/`regress`/`merge`, a damaged file or "
        "files not comparable: one line on stderr naming the file, line, key/value and allowed range; nothing "
        "simulated, no file written |\n"
     << "| 3 | internal error (a bug: please report it with the command line) |\n"
     << "| 4 | output failure (disk full, I/O error, output directory removed or read-only) in `run`, `slice -o`, "
        "`simulate --out` or `merge`: nothing partial is written; a run's finished points stay in the journal "
        "for `--resume` |\n"
     << "| 130 / 143 | SIGINT / SIGTERM: points in flight are finished and journaled, `--resume` completes the run "
        "|\n";
}

void print_columns(const ModelSpec& spec, std::ostream& os) {
  const ResultSchema schema = result_schema(spec, default_settings(spec));
  os << "| name | type | unit (SI) | shown in | where | regress default | meaning |\n"
        "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ResultColumn& c : schema.columns)
    os << "| `" << c.name << "` | " << type_text(c.type) << " | " << c.unit << " | " << c.shown_unit()
       << " | " << views_text(c) << " | " << tolerance_text(c) << " | " << cell(c.description) << " |\n";
}

// The parameter cells: the `cell` object of `roa --cell`'s JSON and the columns a sweep with
// [roa] certify_cells adds (docs/certificates.md, docs/sweeps.md).
void print_cells(std::ostream& os) {
  const ModelSpec& spec = find_model("pm_levitation");
  os << "\n## Parameter cells (pm_levitation)\n\n"
        "`roa --cell NAME=LO:HI` (Python `roa(cell=...)`) adds the object `cell` to the JSON "
        "(docs/certificates.md, \"Whole parameter cells\"):\n\n"
        "| key | shown in | meaning |\n| --- | --- | --- |\n";
  for (const CellJsonKey& k : cell_json_keys(spec))
    os << "| `cell." << k.key << "` | " << k.unit << " | " << cell(k.meaning) << " |\n";
  SolveSettings st = default_settings(spec);
  st.certify_cells = true;
  std::vector<ResultColumn> cols;
  cell_columns(spec, st, cols);
  os << "\nA sweep with `[roa] certify_cells = true` adds these columns to `/results` (docs/sweeps.md, "
        "\"Parameter cells\"); `cell_lo` and `cell_hi` are in the SI unit of the cell axis (attribute "
        "`units`), shown in its config unit:\n\n"
        "| name | type | unit (SI) | shown in | where | regress default | meaning |\n"
        "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const ResultColumn& c : cols)
    os << "| `" << c.name << "` | " << type_text(c.type) << " | " << c.unit << " | " << c.shown_unit() << " | "
       << views_text(c) << " | " << tolerance_text(c) << " | " << cell(c.description) << " |\n";
}

}  // namespace

void add_schema_command(cli::App& app, std::function<int()>& action, const ModelSpec&) {
  auto only = std::make_shared<std::string>();
  auto table = std::make_shared<std::string>();
  cli::App* sub = app.add_subcommand(
      "schema", "print the settings and result-column tables of every model (or of --model) as "
                "Markdown: the reference docs/schema.md");
  sub->add_option("--model", *only, "only this model")->type_name("NAME");
  sub->add_option("--table", *table,
                  "print only one table: status (the status flags and their exit), exit (the exit status), "
                  "states, settings, columns or json (the keys of 'roa --json'; of --model, default " +
                      default_model().name + ")")
      ->type_name("NAME");
  sub->callback([only, table, &action] {
    action = [only, table]() -> int {
      if (!table->empty()) {
        const std::vector<std::string> tables{"status", "exit", "states", "settings", "columns", "json"};
        if (std::find(tables.begin(), tables.end(), *table) == tables.end())
          throw InputError("--table '" + *table + "' is not a table" + did_you_mean(*table, tables) +
                           "; allowed: " + join(tables));
        const ModelSpec& m = (only->empty() ? default_model() : find_model(*only));
        if (*table == "status") print_status(std::cout);
        else if (*table == "exit") print_exit(std::cout);
        else if (*table == "states") print_states(m, std::cout);
        else if (*table == "settings") print_settings(m, std::cout);
        else if (*table == "columns") print_columns(m, std::cout);
        else print_json_keys(m, std::cout);
        return 0;
      }
      std::cout << "# roasweep settings and results, per model\n\n"
                   "Generated by `roasweep schema` (a test checks that this file equals its output).\n"
                   "Every setting has one name: the TOML key in its section, the CLI flag (underscores\n"
                   "become dashes: `--scan-step`), the Python keyword, the HDF5 axis when swept; its\n"
                   "value is in the unit shown. The unit-qualified key (`scan_step_mm`) and the legacy\n"
                   "names listed are accepted as the same setting. Result quantities are stored in SI\n"
                   "in HDF5 (attribute `units`; `display_unit`, `display_per_si` give the shown unit)\n"
                   "and shown in the display unit in JSON (key = name + unit) and text.\n"
                   "\n## Status flags and exit status\n\n"
                   "A point's `status` is `ok` (0) or the sum of these bits (`+`-joined names in JSON and\n"
                   "text). A flag whose exit is 1 means the point has no valid result; the others qualify\n"
                   "a valid result and are information (exit 0) unless `--fail-on` names them.\n\n";
      print_status(std::cout);
      std::cout << "\n";
      print_exit(std::cout);
      for (const ModelSpec* m : models()) {
        if (!only->empty() && m->name != *only) continue;
        std::cout << "\n## " << m->name << "\n\n" << m->summary << " (" << m->source << ").\n\n### Settings\n\n";
        print_settings(*m, std::cout);
        std::cout << "\n### State\n\nThe closed loop's state components (`--plane`, region files, `simulate` "
                     "output), in SI; settings and text show them in thousandths (the `shown in` unit).\n\n";
        print_states(*m, std::cout);
        std::cout << "\n### Result columns\n\n";
        print_columns(*m, std::cout);
      }
      if (only->empty() || *only == "pm_levitation") print_cells(std::cout);
      return 0;
    };
  });
}

}  // namespace roasweep
