// The list page: campaigns, studies and runs of the store with their state and best y,
// refreshed every second. "?campaign=NAME" lists that campaign's runs; a campaign's name leads
// to its page (tables and plots).
"use strict";

(() => {
  const { api, element, state, format, poll, Table } = dashboard;
  const campaign = new URLSearchParams(window.location.search).get("campaign");
  const runLink = (name) => element("a", { href: `run?name=${encodeURIComponent(name)}`,
                                           text: name });
  const campaignLink = (name) => element("a", {
    href: `campaign?name=${encodeURIComponent(name)}`, text: name });
  const campaignRunsLink = (name) => element("a", {
    href: `./?campaign=${encodeURIComponent(name)}`, text: "runs" });

  const RUN_COLUMNS = [
    { key: "name", label: "run", cell: runLink },
    { key: "kind", label: "kind" },
    { key: "status", label: "state", cell: state },
    { key: "n_trials", label: "trials" },
    { key: "best_y", label: "best y", cell: (v) => format(v) },
    { key: "best_trial", label: "best trial" },
    { key: "created", label: "created" },
    { key: "finished", label: "finished" },
  ];
  const CAMPAIGN_COLUMNS = [
    { key: "name", label: "campaign", cell: campaignLink },
    { key: "status", label: "state", cell: state },
    { key: "n_finished", label: "finished runs" },
    { key: "n_runs", label: "runs" },
    { key: "runs_link", label: "", cell: (_, row) => campaignRunsLink(row[0]) },
    { key: "n_trials", label: "trials" },
    { key: "best_y", label: "best y", cell: (v) => format(v) },
    { key: "created", label: "created" },
  ];
  const asRows = (items, columns) => items.map((item) => columns.map((c) => item[c.key]));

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

  poll(async () => {
    const data = await api("api/runs");
    document.getElementById("store").textContent = data.store;
    const mine = campaign
      ? data.runs.filter((r) => r.campaign === campaign)
      : data.runs.filter((r) => r.campaign === null && !["study", "campaign"].includes(r.kind));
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
