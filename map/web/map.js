// The roadwork map page: draws the sites of /api/sites coloured by state, the vehicle tracks of
// /api/tracks, a legend and a scale bar, and a list of the sites beside the map. Clicking a site
// (on the map or in the list) opens its popup with the history from /api/sites/<id>; the address
// /#site=<id> opens that popup on load, so a link can point at one site. Every 30 s the sites and
// tracks are read again and redrawn, keeping the view and an open popup.
//
// When the first load has finished, <body data-ready="1"> (or "error", with the reason in
// #status): a headless browser run waits for that before it reads the page. data-refreshes
// counts the refreshes drawn since.
(function () {
  'use strict';

  const STATES = [
    {name: 'new', colour: '#1f6fd1', label: 'new (one drive)'},
    {name: 'confirmed', colour: '#1e9e3a', label: 'confirmed (seen again)'},
    {name: 'changed', colour: '#e8790c', label: 'changed (outline differs)'},
    {name: 'gone', colour: '#808080', label: 'gone (passed, nothing seen)'},
  ];
  const REFRESH_MS = 30000;
  // Purple, so that a track never reads as the grey of a gone site.
  const TRACK_COLOUR = '#6a51a3';
  const OBJECT_LABELS = {
    barrier: ['barrier', 'barriers'],
    traffic_cone: ['traffic cone', 'traffic cones'],
    panel_pass_left: ['pass-left panel', 'pass-left panels'],
    panel_pass_right: ['pass-right panel', 'pass-right panels'],
  };

  const statusLine = document.getElementById('status');
  const summaryLine = document.getElementById('summary');
  const trackLine = document.getElementById('track-summary');
  const siteList = document.getElementById('site-list');

  function finish(ok, message) {
    if (message) statusLine.textContent = message;
    document.body.dataset.ready = ok ? '1' : 'error';
  }

  // A failure after the page has loaded (a click, a new #site=): shown, the page stays usable.
  function report(e) {
    statusLine.textContent = String((e && e.message) || e);
  }

  function stateInfo(name) {
    return STATES.find((s) => s.name === name) || {name: name, colour: '#000000', label: name};
  }

  function escapeHtml(text) {
    return String(text).replace(/[&<>"']/g, (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;'}[c]));
  }

  function plural(n, one, many) {
    return n + ' ' + (n === 1 ? one : many);
  }

  function objectsText(objects) {
    const parts = [];
    for (const [name, n] of Object.entries(objects || {})) {
      if (!n) continue;
      const label = OBJECT_LABELS[name] || [name, name];
      parts.push(plural(n, label[0], label[1]));
    }
    return parts.length ? parts.join(', ') : 'none counted';
  }

  function metres(m) {
    return (m < 10 ? m.toFixed(1) : m.toFixed(0)) + ' m';
  }

  // "9 s", "2 min 5 s": how long an observation lasted, from its two UTC strings.
  function duration(from, to) {
    const s = Math.max(0, Math.round((Date.parse(to) - Date.parse(from)) / 1000));
    if (!Number.isFinite(s)) return '?';
    return s < 60 ? s + ' s' : Math.floor(s / 60) + ' min ' + (s % 60) + ' s';
  }

  async function fetchJson(url) {
    const response = await fetch(url, {cache: 'no-store'});
    if (!response.ok) {
      const text = await response.text();
      throw new Error(url + ': HTTP ' + response.status + (text ? ': ' + text : ''));
    }
    return response.json();
  }

  // GeoJSON [lon, lat] to Leaflet's [lat, lon].
  const latLng = (p) => [p[1], p[0]];

  // A site's outline as it is: a Polygon, or for a degenerate outline a line or a point.
  function siteLayer(feature) {
    const state = stateInfo(feature.properties.state);
    const style = {
      color: state.colour,
      weight: 2,
      fillColor: state.colour,
      fillOpacity: feature.properties.state === 'gone' ? 0.12 : 0.35,
      dashArray: feature.properties.state === 'gone' ? '5 4' : null,
      className: 'site-outline site-state-' + state.name + ' site-' + feature.properties.id,
    };
    const g = feature.geometry;
    if (!g) return null;
    if (g.type === 'Polygon') return L.polygon(g.coordinates.map((ring) => ring.map(latLng)), style);
    if (g.type === 'LineString') return L.polyline(g.coordinates.map(latLng), Object.assign(style, {weight: 4}));
    if (g.type === 'Point') return L.circleMarker(latLng(g.coordinates), Object.assign(style, {radius: 6}));
    return null;
  }

  function trackLayer(feature) {
    const style = {color: TRACK_COLOUR, weight: 1.5, opacity: 0.8, interactive: true, className: 'vehicle-track'};
    const g = feature.geometry;
    const layer = g.type === 'LineString' ? L.polyline(g.coordinates.map(latLng), style)
                                          : L.circleMarker(latLng(g.coordinates), Object.assign(style, {radius: 2}));
    const p = feature.properties;
    layer.bindTooltip(escapeHtml(p.vehicle) + ', drive ' + escapeHtml(p.drive) +
                      (p.start_time ? '<br>' + escapeHtml(p.start_time) + ' – ' + escapeHtml(p.end_time) : ''));
    return layer;
  }

  function summaryText(features) {
    const counts = {};
    for (const f of features) counts[f.properties.state] = (counts[f.properties.state] || 0) + 1;
    const parts = STATES.filter((s) => counts[s.name]).map((s) => counts[s.name] + ' ' + s.name);
    const head = plural(features.length, 'site', 'sites');
    return parts.length ? head + ': ' + parts.join(', ') : head;
  }

  function popupHtml(history) {
    const p = history.site.properties;
    const state = stateInfo(p.state);
    let html = '<div class="site-popup" id="site-popup-' + p.id + '" data-site-id="' + p.id + '">';
    html += '<h2>Site ' + p.id + ': <span class="site-state" style="color:' + state.colour + '">' +
            escapeHtml(p.state) + '</span></h2>';
    html += '<p class="facts">';
    html += 'first seen <span class="first-seen">' + escapeHtml(p.first_seen) + '</span><br>';
    html += 'last seen <span class="last-seen">' + escapeHtml(p.last_seen) + '</span>';
    if (p.last_vehicle) html += ' by ' + escapeHtml(p.last_vehicle);
    html += '<br>';
    if (p.gone_since) html += 'gone since <span class="gone-since">' + escapeHtml(p.gone_since) + '</span><br>';
    html += '<span class="counts">' + plural(p.observation_count, 'observation', 'observations') + ' on ' +
            plural(p.drive_count, 'drive', 'drives') + '</span><br>';
    html += metres(p.length_m) + ' long, ' + metres(p.depth_m) + ' deep<br>';
    html += 'objects: ' + escapeHtml(objectsText(p.objects));
    html += '</p>';

    html += '<h3>Observations</h3><table class="observations"><tr><th>vehicle</th><th>drive</th>' +
            '<th>seen (for how long)</th><th>objects</th></tr>';
    for (const o of history.observations) {
      html += '<tr class="observation"><td class="vehicle">' + escapeHtml(o.vehicle) + '</td><td class="drive">' +
              escapeHtml(o.drive) + '</td><td class="seen"><span class="first-seen">' + escapeHtml(o.first_seen) +
              '</span> (' + duration(o.first_seen, o.last_seen) + ')</td><td>' + escapeHtml(objectsText(o.objects)) +
              '</td></tr>';
    }
    html += '</table>';

    html += '<h3>Passes that saw nothing</h3>';
    if (history.passes.length === 0) {
      html += '<p class="facts no-passes">none</p>';
    } else {
      html += '<table class="passes"><tr><th>vehicle</th><th>drive</th><th>time</th></tr>';
      for (const q of history.passes) {
        html += '<tr class="pass"><td class="vehicle">' + escapeHtml(q.vehicle) + '</td><td class="drive">' +
                escapeHtml(q.drive) + '</td><td>' + escapeHtml(q.time) + '</td></tr>';
      }
      html += '</table>';
    }
    return html + '</div>';
  }

  function siteFromHash() {
    const m = /(?:^#|&)site=(\d+)/.exec(window.location.hash);
    return m ? Number(m[1]) : null;
  }

  async function main() {
    if (typeof L === 'undefined') {
      summaryLine.textContent = 'no map';
      finish(false, 'Leaflet did not load from /leaflet/leaflet.js: is Debian\'s libjs-leaflet installed, ' +
                    'or does `roadwork map serve --leaflet-dir` point at it?');
      return;
    }
    // No tile layer: the map has no zoom limit of its own, so give it one.
    // No fading: a popup opened by a deep link is there at once, also in a headless screenshot.
    const map = L.map('map', {maxZoom: 22, zoomSnap: 0.25, fadeAnimation: false});
    L.control.scale({imperial: false, maxWidth: 160}).addTo(map);

    const legend = L.control({position: 'bottomleft'});
    legend.onAdd = function () {
      const div = L.DomUtil.create('div', 'legend');
      div.id = 'legend';
      div.innerHTML = STATES.map((s) => '<div class="legend-item legend-' + s.name + '"><span class="swatch" style="background:' +
                                        s.colour + '"></span>' + escapeHtml(s.label) + '</div>').join('') +
                      '<div class="legend-item legend-track"><span class="track-swatch" style="border-color:' + TRACK_COLOUR +
                      '"></span>vehicle track</div>';
      return div;
    };
    legend.addTo(map);

    // Tracks below the sites: the groups are added in that order and keep it when refilled.
    const trackGroup = L.featureGroup().addTo(map);
    const siteGroup = L.featureGroup().addTo(map);
    const layers = new Map();  // site id -> layer, of the latest drawing
    const histories = new Map();  // site id -> popup html, once loaded; emptied by every drawing
    let drawing = 0;  // counts the drawings, so a history fetched for an older one is not cached
    let bounds = L.latLngBounds([]);  // of the sites and tracks drawn
    let fitted = false;  // the view is fitted to the data once, never again: a refresh keeps it

    // Draws the sites and tracks afresh (the outlines, the list, the summaries) and forgets the
    // cached histories, which may be older than the new drawing.
    function draw(sites, tracks) {
      ++drawing;
      histories.clear();
      layers.clear();
      trackGroup.clearLayers();
      siteGroup.clearLayers();
      for (const f of tracks.features) trackGroup.addLayer(trackLayer(f));
      trackLine.textContent = plural(tracks.features.length, 'vehicle track', 'vehicle tracks');

      for (const f of sites.features) {
        const layer = siteLayer(f);
        if (!layer) continue;
        layer.bindPopup('loading site ' + f.properties.id + '…', {maxWidth: 540, minWidth: 300});
        layer.on('click', () => { showSite(f.properties.id, 'click').catch(report); });
        layer.addTo(siteGroup);
        layers.set(f.properties.id, layer);
      }
      summaryLine.textContent = summaryText(sites.features);

      siteList.textContent = '';
      for (const f of sites.features) {
        const p = f.properties;
        const li = document.createElement('li');
        li.className = 'site-item site-state-' + p.state;
        li.id = 'site-item-' + p.id;
        li.dataset.siteId = p.id;
        li.innerHTML = '<span class="swatch" style="background:' + stateInfo(p.state).colour + '"></span>Site ' + p.id +
                       ': ' + escapeHtml(p.state) + '<span class="when">last seen ' + escapeHtml(p.last_seen) + '</span>';
        li.addEventListener('click', () => { showSite(p.id, 'list').catch(report); });
        siteList.appendChild(li);
      }

      bounds = siteGroup.getLayers().length ? siteGroup.getBounds().extend(trackGroup.getBounds()) : trackGroup.getBounds();
      if (fitted) return;
      if (bounds.isValid()) {
        map.fitBounds(bounds, {padding: [24, 24], maxZoom: 20});
        fitted = true;
      } else {
        map.setView([0, 0], 2);
      }
    }

    // Runs `change` on a layer's popup without Leaflet panning the map to show it.
    function withoutPan(layer, change) {
      const popup = layer.getPopup();
      popup.options.autoPan = false;
      try {
        change();
      } finally {
        popup.options.autoPan = true;
      }
    }

    // The site's history as popup html: cached, or fetched (and cached if no drawing came since).
    async function historyHtml(id) {
      if (histories.has(id)) return histories.get(id);
      const asked = drawing;
      const html = popupHtml(await fetchJson('/api/sites/' + id));
      if (asked === drawing) histories.set(id, html);
      return html;
    }

    // Opens a site's popup with its history. how: 'click' (on the map: Leaflet pans to fit the
    // popup), 'list' (zoom to the site first), 'link' (a deep link: keep every site in view and
    // make room for the popup around them, so the linked site shows among the others).
    async function showSite(id, how) {
      if (!layers.has(id)) throw new Error('no site ' + id + ' on this map');
      if (window.location.hash !== '#site=' + id) history.replaceState(null, '', '#site=' + id);
      if (how === 'list') map.fitBounds(L.featureGroup([layers.get(id)]).getBounds(), {padding: [60, 60], maxZoom: 19});
      const html = await historyHtml(id);
      // A refresh may have drawn the map again meanwhile: use the layer that is there now.
      const layer = layers.get(id);
      if (!layer) throw new Error('site ' + id + ' is no longer on this map');
      layer.setPopupContent(html);
      const popup = layer.getPopup();
      if (how !== 'link' || !bounds.isValid()) {
        layer.openPopup();
        return;
      }
      withoutPan(layer, () => layer.openPopup());
      if (!fitWithPopup(layer, popup.getElement())) {
        layer.closePopup();  // the window is too small for both: let Leaflet pan to the popup
        layer.openPopup();
      }
    }

    // The largest zoom (from the data's own fit down) at which the data and the popup, which
    // stands above the layer's centre, fit in the window together; the view is set there.
    function fitWithPopup(layer, box) {
      const size = map.getSize();
      const margin = 24;
      const w = box.offsetWidth, h = box.offsetHeight + 24;  // 24: the popup's tip below it
      const anchor = layer.getCenter ? layer.getCenter() : layer.getLatLng();
      const start = map.getBoundsZoom(bounds, false, L.point(2 * margin, 2 * margin));
      for (let z = Math.min(start, 20); z >= map.getMinZoom(); z -= 0.25) {
        const a = map.project(anchor, z);
        const nw = map.project(bounds.getNorthWest(), z), se = map.project(bounds.getSouthEast(), z);
        const minX = Math.min(nw.x, a.x - w / 2), maxX = Math.max(se.x, a.x + w / 2);
        const minY = Math.min(nw.y, a.y - h), maxY = Math.max(se.y, a.y);
        if (maxX - minX <= size.x - 2 * margin && maxY - minY <= size.y - 2 * margin) {
          map.setView(map.unproject(L.point((minX + maxX) / 2, (minY + maxY) / 2), z), z, {animate: false});
          return true;
        }
      }
      return false;
    }

    // Every REFRESH_MS the sites and tracks are read again (the server reads the store per
    // request, so drives ingested meanwhile appear). The view stays where the user left it; an
    // open popup stays open where it was, first with what it showed, then with the fresh history.
    // A failed refresh is shown in #status and the last drawing kept until one succeeds.
    let refreshFailed = false;
    let refreshes = 0;
    async function refresh() {
      try {
        const [sites, tracks] = await Promise.all([fetchJson('/api/sites'), fetchJson('/api/tracks')]);
        let open = null;
        for (const [id, layer] of layers) {
          if (layer.isPopupOpen()) {
            open = {id: id, at: layer.getPopup().getLatLng(), content: layer.getPopup().getContent()};
          }
        }
        draw(sites, tracks);
        if (refreshFailed) statusLine.textContent = '';
        refreshFailed = false;
        const layer = open && layers.get(open.id);
        if (layer) {
          layer.setPopupContent(open.content);
          withoutPan(layer, () => layer.openPopup(open.at));
          const html = await historyHtml(open.id);
          if (layers.get(open.id) === layer && layer.isPopupOpen()) withoutPan(layer, () => layer.setPopupContent(html));
        }
        document.body.dataset.refreshes = String(++refreshes);
      } catch (e) {
        refreshFailed = true;
        report('refreshing the map failed: ' + String((e && e.message) || e));
      } finally {
        window.setTimeout(refresh, REFRESH_MS);
      }
    }

    // The first load: the page is ready (data-ready) when it and a deep link's popup are shown.
    let sites, tracks;
    try {
      [sites, tracks] = await Promise.all([fetchJson('/api/sites'), fetchJson('/api/tracks')]);
    } catch (e) {
      summaryLine.textContent = 'no data';
      map.setView([0, 0], 2);
      finish(false, String(e.message || e));
      window.setTimeout(refresh, REFRESH_MS);  // the store may be back by then
      return;
    }
    draw(sites, tracks);
    window.setTimeout(refresh, REFRESH_MS);

    window.addEventListener('hashchange', () => {
      const id = siteFromHash();
      if (id !== null) showSite(id, 'link').catch(report);
    });

    const linked = siteFromHash();
    if (linked !== null) {
      try {
        await showSite(linked, 'link');
      } catch (e) {
        finish(false, String(e.message || e));
        return;
      }
    }
    finish(true);
  }

  main().catch((e) => finish(false, 'the page failed: ' + String(e.message || e)));
})();
