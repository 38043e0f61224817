// The page's CSS (system fonts only: the page never touches the network).
export const CSS = `
html, body { margin: 0; height: 100%; overflow: hidden; background: #0b1f33; }
body { font: 13px/1.35 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: #eaf2fa; }
#view3d { position: absolute; inset: 0; display: block; width: 100%; height: 100%; }
.panel { position: absolute; background: rgba(8, 24, 40, 0.78); border-radius: 6px; padding: 8px 10px; }
#hud { top: 10px; left: 10px; min-width: 210px; }
#title { font-weight: 600; font-size: 14px; margin-bottom: 2px; }
#clock { font: 600 26px/1.1 ui-monospace, "DejaVu Sans Mono", monospace; letter-spacing: .5px; }
#clock-utc { opacity: .75; font-size: 12px; }
#wind { display: flex; align-items: center; gap: 8px; margin-top: 6px; }
#wind-dial { width: 54px; height: 54px; }
#wind-text { font-size: 13px; }
#fleet { top: 10px; right: 10px; max-height: calc(100% - 190px); overflow-y: auto; padding: 6px 6px; }
#fleet .head, .boat-row { display: grid; grid-template-columns: 26px 12px minmax(70px, 120px) repeat(6, 52px) 62px; gap: 2px; align-items: center; }
#fleet .head { font-size: 11px; opacity: .75; padding: 0 4px 4px; border-bottom: 1px solid rgba(255,255,255,.15); }
#boat-list { display: flex; flex-direction: column; }
.boat-row { padding: 1px 4px; cursor: pointer; border-radius: 3px; font-variant-numeric: tabular-nums; }
.boat-row:hover { background: rgba(255,255,255,.08); }
.boat-row.selected { background: rgba(255, 225, 77, .22); }
.boat-row .num, #fleet .head .num { text-align: right; }
.boat-row .name { overflow: hidden; white-space: nowrap; text-overflow: ellipsis; }
.swatch { width: 10px; height: 10px; border-radius: 2px; display: inline-block; }
#bar { left: 10px; right: 10px; bottom: 10px; padding: 6px 10px 8px; }
#strip-wrap { position: relative; height: 58px; margin: 0 0 4px; }
#wind-strip { width: 100%; height: 58px; display: block; cursor: pointer; }
#strip-cursor { position: absolute; left: 0; top: 0; bottom: 0; width: 2px; will-change: transform; background: #ffe14d; pointer-events: none; }
#controls { display: flex; align-items: center; gap: 8px; flex-wrap: wrap; }
#controls label { opacity: .8; font-size: 12px; }
#slider { flex: 1 1 300px; min-width: 200px; margin: 0 7px; accent-color: #ffe14d; }
button, select { font: inherit; color: #0b1f33; background: #eaf2fa; border: 0; border-radius: 4px; padding: 3px 8px; }
#play { min-width: 58px; font-weight: 600; }
#fleet.air .head, #fleet.air .boat-row { grid-template-columns: 26px 12px minmax(70px, 120px) repeat(6, 52px) 62px 128px; }
#fleet .head .air, .boat-row .air { white-space: nowrap; overflow: hidden; text-overflow: ellipsis; font-size: 12px; padding-left: 6px; }
.boat-row.dirty { box-shadow: inset 3px 0 0 #ff7a1a; }
.boat-row.dirty .air { color: #ffb27a; }
.boat-row.penalty .name { color: #ffe14d; }
#shadow-toggle.on { background: #ffe14d; }
#incidents { top: 150px; left: 10px; max-width: 300px; max-height: calc(100% - 330px); overflow-y: auto; font-size: 12px; padding: 6px 8px; }
#incidents .head { font-size: 11px; opacity: .75; padding-bottom: 3px; border-bottom: 1px solid rgba(255,255,255,.15); }
.incident { display: flex; gap: 6px; align-items: center; cursor: pointer; opacity: .45; padding: 1px 2px; border-radius: 3px; }
.incident.past { opacity: 1; }
.incident:hover { background: rgba(255,255,255,.08); }
.incident .when { font-variant-numeric: tabular-nums; min-width: 34px; text-align: right; }
.incident.contact { color: #ff8797; }
#legend { position: absolute; left: 10px; bottom: 120px; font-size: 11px; opacity: .85; }
#legend span { margin-right: 10px; }
#message { position: absolute; top: 40%; left: 0; right: 0; text-align: center; font-size: 16px; }
`;
