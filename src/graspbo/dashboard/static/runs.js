// The list page: campaigns, studies and runs of the store with their settings, state, best y
// and answer, refreshed every second. "?campaign=NAME" lists that campaign's runs; a
// campaign's name leads to its page (tables and plots). Runs are filtered by object, robot,
// mode and strategy; the ticked ones are compared on one chart or downloaded as CSV.
"use strict";

(() => {
  const { api, download, element, engineName, state, format, poll, when, Table } = dashboard;
  const campaign = new URLSearchParams(window.location.search).get("campaign");
  const runLink = (name) => element("a", { href: `run?name=${encodeURIComponent(name)}`,
                                           text: name });
  const campaignLink = (name) => element("a", {
    href: `campaign?name=${encodeURIComponent(name)}`, text: name });
  const campaignRunsLink = (name) => element("a", {
    href: `./?campaign=${encodeURIComponent(name)}`, text: "runs" });
  const SETTINGS = ["object", "robot", "mode", "strategy"];

  let texts = new Map(); // run or campaign name -> its state's phrase
  const stateCell = (label, row) => state(label, texts.get(row[0]) || "");
  const selected = new Set();
  function tick(name) {
    const box = element("input", { type: "checkbox", "aria-label": `select ${name}` });
    box.checked = selected.has(name);
    box.addEventListener("change", () => {
      if (box.checked) selected.add(name); else selected.delete(name);
      showSelection();
    });
    return box;
  }
  // The answer's lifts in the robustness check (and in the other engine when it lifted there
  // too), or the check's state before it chose.
  function checkText(check) {
    if (check === null) return null;
    if (check.lifts === null) return `check ${check.state}`;
    const verb = check.test === "transport" ? "carried" : "lifts";
    const text = `#${check.trial}: ${check.lifts}/${check.attempts} ${verb}`;
    if (!check.other_engine) return text;
    return `${text}, ${check.other_lifts}/${check.other_attempts} in `
           + engineName(check.other_engine);
  }

  const RUN_COLUMNS = [
    { key: "name", label: "run", cell: runLink },
    { key: "object", label: "object" },
    { key: "robot", label: "robot" },
    { key: "mode", label: "mode" },
    { key: "strategy", label: "strategy" },
    { key: "kind", label: "kind" },
    { key: "state", label: "state", cell: stateCell },
    { key: "n_trials", label: "trials" },
    { key: "best_y", label: "best y", cell: (v) => format(v) },
    { key: "best_trial", label: "best trial" },
    { key: "check", label: "answer (lifts)", value: (run) => checkText(run.check) },
    { key: "created", label: "created", cell: when },
    { key: "finished", label: "finished", cell: when },
    { key: "select", label: "", value: (run) => run.name, cell: tick },
  ];
  const CAMPAIGN_COLUMNS = [
    { key: "name", label: "campaign", cell: campaignLink },
    { key: "state", label: "state", cell: stateCell },
    { key: "n_finished", label: "finished runs" },
    { key: "n_runs", label: "runs" },
    { key: "runs_link", label: "", cell: (_, row) => campaignRunsLink(row[0]) },
    { key: "n_trials", label: "trials" },
    { key: "best_y", label: "best y", cell: (v) => format(v) },
    { key: "created", label: "created", cell: when },
  ];
  const asRows = (items, columns) => items.map((item) => columns.map((c) =>
    (c.value ? c.value(item) : item[c.key])));

  const runs = new Table(document.getElementById("runs"));
  const studies = new Table(document.getElementById("studies"));
  const campaigns = new Table(document.getElementById("campaigns"));
  document.getElementById("runs-filter").addEventListener("input", (event) => {
    runs.setText(event.target.value);
  });
  if (campaign) {
    document.getElementById("runs-title").replaceChildren(
      "Runs of campaign ", campaignLink(campaign), " (",
      element("a", { href: "./", text: "all runs" }), ")");
  }

  // One select per setting, offering the values the listed runs have.
  const filters = Object.fromEntries(SETTINGS.map((key) =>
    [key, document.getElementById(`filter-${key}`)]));
  function applyFilters() {
    const chosen = SETTINGS.map((key) => [RUN_COLUMNS.findIndex((c) => c.key === key),
                                          filters[key].value]).filter(([, value]) => value);
    runs.setFilter(chosen.length
      ? (row) => chosen.every(([at, value]) => row[at] === value) : null);
  }
  for (const key of SETTINGS) filters[key].addEventListener("change", applyFilters);
  function offer(items) {
    for (const key of SETTINGS) {
      const values = [...new Set(items.map((r) => r[key]).filter((v) => v !== null))].sort();
      const known = [...filters[key].options].slice(1).map((o) => o.value);
      if (values.join("\n") === known.join("\n")) continue;
      const choice = filters[key].value;
      filters[key].replaceChildren(element("option", { value: "", text: `every ${key}` }),
        ...values.map((value) => element("option", { value, text: value })));
      filters[key].value = values.includes(choice) ? choice : "";
    }
  }

  // The ticked runs: compared on one chart, or their trials downloaded as CSV.
  const compare = document.getElementById("compare");
  const csv = document.getElementById("download-csv");
  const names = () => [...selected].map((n) => `name=${encodeURIComponent(n)}`).join("&");
  function showSelection() {
    compare.disabled = selected.size === 0;
    csv.disabled = selected.size === 0;
    document.getElementById("selected").textContent =
      selected.size ? `${selected.size} selected` : "tick runs to compare or download them";
  }
  compare.addEventListener("click", () => { window.location.href = `compare?${names()}`; });
  csv.addEventListener("click", () => download(`api/trials.csv?${names()}`, "trials.csv"));
  showSelection();

  poll(async () => {
    const data = await api("api/runs");
    document.getElementById("store").textContent = data.store;
    texts = new Map([...data.runs, ...data.campaigns].map((r) => [r.name, r.state_text]));
    const mine = campaign
      ? data.runs.filter((r) => r.campaign === campaign)
      : data.runs.filter((r) => r.campaign === null && !["study", "campaign"].includes(r.kind));
    offer(mine);
    applyFilters();
    runs.update(RUN_COLUMNS, asRows(mine, RUN_COLUMNS));
    const studyRuns = data.runs.filter((r) => r.kind === "study");
    document.getElementById("studies-section").hidden = campaign !== null || !studyRuns.length;
    studies.update(RUN_COLUMNS, asRows(studyRuns, RUN_COLUMNS));
    document.getElementById("campaigns-section").hidden =
      campaign !== null || !data.campaigns.length;
    campaigns.update(CAMPAIGN_COLUMNS, asRows(data.campaigns, CAMPAIGN_COLUMNS));
    document.body.dataset.runs = String(data.runs.length);
  }, () => 1000);
})();
