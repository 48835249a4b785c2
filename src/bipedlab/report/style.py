"""The page's stylesheet (inline, so the page needs no other file)."""

CSS = """
:root { --fg:#1d2330; --muted:#667085; --bg:#f4f6fa; --card:#fff; --line:#e3e7ef; --accent:#2f5fd0;
        --ok:#127a45; --okbg:#e7f6ee; --bad:#b42318; --badbg:#fdecea; --na:#8a6d00; --nabg:#fff6d6; }
* { box-sizing: border-box; }
body { margin:0; background:var(--bg); color:var(--fg);
       font: 14px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
header.top { background: linear-gradient(120deg, #1c2b4a, #2f5fd0); color:#fff; padding:28px 40px 18px; }
header.top h1 { margin:0 0 4px; font-size:26px; font-weight:650; letter-spacing:.2px; }
header.top .summary { margin:0 0 10px; opacity:.9; font-size:15px; }
header.top .meta { display:flex; flex-wrap:wrap; gap:6px 10px; font-size:12.5px; }
header.top .meta span { background:rgba(255,255,255,.14); border-radius:999px; padding:2px 10px; }
nav.toc { display:flex; flex-wrap:wrap; gap:6px; margin-top:14px; }
nav.toc a { color:#fff; text-decoration:none; font-size:12.5px; border:1px solid rgba(255,255,255,.35);
            border-radius:6px; padding:2px 9px; }
nav.toc a:hover { background:rgba(255,255,255,.15); }
main { max-width:1480px; margin:0 auto; padding:22px 32px 40px; }
.card { background:var(--card); border:1px solid var(--line); border-radius:10px; padding:18px 22px; margin:0 0 18px;
        box-shadow:0 1px 2px rgba(16,24,40,.04); }
.card h2 { margin:0 0 12px; font-size:17px; font-weight:620; }
.card h3 { margin:16px 0 8px; font-size:14px; font-weight:600; color:#344054; }
.subtitle, .muted { color:var(--muted); margin:-6px 0 10px; font-size:12.5px; }
.two-col { display:grid; grid-template-columns: repeat(auto-fit, minmax(420px, 1fr)); gap:0 24px; align-items:start; }
.table-wrap { width:fit-content; max-width:100%; min-width:min(100%, 560px); overflow-x:auto; max-height:560px; overflow-y:auto; border:1px solid var(--line); border-radius:8px; }
table.data { border-collapse:collapse; width:100%; font-size:13px; }
table.data th.num { text-align:right; }
table.data th { position:sticky; top:0; background:#f0f3f9; text-align:left; font-weight:600; color:#344054;
                border-bottom:1px solid var(--line); padding:6px 10px; white-space:nowrap; }
table.data td { border-bottom:1px solid #eef1f6; padding:5px 10px; vertical-align:top; }
table.data tbody tr:nth-child(even) { background:#fafbfd; }
table.data tbody tr:hover { background:#eef3ff; }
table.data td.num { text-align:right; font-variant-numeric: tabular-nums; font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size:12.5px; }
table.kv td:first-child { font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size:12.5px; color:#344054; }
table.compare tr.agree td:last-child { color:var(--ok); font-weight:600; }
table.compare tr.disagree { background:var(--badbg) !important; }
table.compare tr.disagree td:last-child { color:var(--bad); font-weight:700; }
table.compare tr.unknown td:last-child { color:var(--na); }
.badge { display:inline-block; border-radius:999px; padding:1px 10px; font-size:12px; font-weight:600; margin-left:8px; vertical-align:2px; }
.badge.ok { background:var(--okbg); color:var(--ok); } .badge.bad { background:var(--badbg); color:var(--bad); }
.notes { white-space:pre-wrap; background:#f8f9fc; border-left:3px solid var(--accent); padding:10px 14px; border-radius:4px; margin:12px 0 0; }
.grid { display:grid; grid-template-columns: repeat(auto-fit, minmax(440px, 1fr)); gap:16px; }
figure { margin:0; background:#fff; border:1px solid var(--line); border-radius:8px; padding:8px; }
figure img { max-width:100%; height:auto; display:block; margin:0 auto; border-radius:4px; }
figure.video { max-width:960px; }
figure video { width:100%; max-height:70vh; display:block; background:#000; border-radius:4px; }
figcaption { font-size:12.5px; color:var(--muted); padding:6px 2px 0; }
code { font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size:12px; background:#f0f3f9; padding:0 4px; border-radius:4px; }
.plot-grid { display:grid; grid-template-columns: repeat(auto-fill, minmax(560px, 1fr)); gap:14px; }
.plot-grid.single { grid-template-columns: 1fr; }
.plot { border:1px solid var(--line); border-radius:8px; padding:4px; min-width:0; }
.markdown { overflow-x:auto; } .markdown h1, .markdown h2, .markdown h3 { font-size:14px; margin:10px 0 6px; }
.markdown table { border:1px solid var(--line); border-radius:8px; width:auto; min-width:min(100%, 560px); }
.markdown td, .markdown th { text-align:left; }
ul.problems { margin:0; padding-left:18px; color:var(--na); }
.replay { margin:0 0 16px; } .replay h3 { margin-top:4px; }
.replay-stage { position:relative; width:100%; min-height:320px; border:1px solid var(--line); border-radius:8px; overflow:hidden; background:#f7f8fb; }
.replay-canvas { display:block; width:100%; }
.replay-bar { display:flex; align-items:center; gap:10px; margin:8px 0 4px; flex-wrap:wrap; }
.replay-bar input.replay-time { flex:1; min-width:200px; }
.replay-bar button, .replay-bar select { font:inherit; font-size:12.5px; padding:2px 10px; border:1px solid var(--line); border-radius:6px; background:#fff; cursor:pointer; }
.replay-clock { font-family: ui-monospace, SFMono-Regular, Menlo, monospace; font-size:12.5px; min-width:150px; }
.replay-layers { display:flex; gap:14px; flex-wrap:wrap; font-size:12.5px; color:#344054; }
.replay-layers label.absent { color:#b0b7c3; text-decoration:line-through; }
.replay-error { color:var(--bad); background:var(--badbg); border-radius:6px; padding:10px 14px; margin:0; }
footer { color:var(--muted); font-size:12px; text-align:center; padding:10px 0 30px; }
"""
