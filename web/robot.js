// The Robot card: the built-in examples (the paper's RX90 + MA-I, a UR5 carrying an Allegro
// hand from their real URDF files) and your own robot from URDF and STL files, picked or dropped
// (several at once). URDF files are kept by name and offered as the robot and the hand to mount;
// STL files go to the demo's mesh library, where a link's `package://…/meshes/NAME.STL` or
// relative path finds them by file name. Links whose mesh is missing show as the stick figure,
// said in the card's note, not as an error.

import { count } from './transport.js';

const EXAMPLES = {
  'ur5-allegro': {
    arm: 'robots/ur5/ur5.urdf',
    hand: 'robots/allegro_hand_right/allegro_hand_description_right.urdf',
    meshDir: 'robots/allegro_hand_right/meshes/',
    // Fingers along the flange's tool axis (x of ee_link).
    attach: { at: 'ee_link', mount: [0, 0, 95, 0, 0, 0] },
    continuousRangeDeg: 360,
  },
};

/**
 * @param {(id: string) => HTMLElement} $
 * @param {import('./pkg/graspik.js').Demo} demo
 * @param {{ showTransient: (e: unknown) => void, modelChanged: () => void }} hooks
 */
export function attachRobot($, demo, hooks) {
  /** @type {Map<string, string>} URDF texts by file name. */
  const urdfs = new Map();
  const form = /** @type {HTMLFormElement} */ ($('robot-import'));
  const note = $('robot-note');
  const api = { busy: false, lastError: null, loaded: '' };

  const fileName = (path) => path.split(/[\\/]/).pop();
  const setNote = (text) => { note.textContent = text; };

  function describe(what) {
    const missing = demo.missingMeshes();
    const info = demo.modelInfo();
    // The meshes this robot's links use, not every file loaded so far (an earlier robot's).
    const used = demo.usedMeshCount();
    const meshes = missing.length === 0
      ? (used > 0 ? count(used, 'mesh', 'meshes') : 'no meshes (stick figure)')
      : `${count(missing.length, 'mesh file')} missing, shown as the stick figure: ${missing.map(fileName).join(', ')}`;
    setNote(`${what}: ${count(info.armDof, 'arm joint')}, ${count(info.fingerStarts.length, 'finger')}, ${count(info.dof, 'joint')}; ${meshes}.`);
    document.title = `graspik · ${info.name || what}`;
  }

  function refreshForm() {
    const names = [...urdfs.keys()];
    form.hidden = names.length === 0;
    for (const [sel, withNone] of [[form.arm, false], [form.hand, true]]) {
      const keep = sel.value;
      sel.innerHTML = '';
      if (withNone) sel.add(new Option('none', ''));
      for (const n of names) sel.add(new Option(n, n));
      if (names.includes(keep) || (withNone && keep === '')) sel.value = keep;
    }
  }

  /** Shows an error in the card's note (replacing whatever it said) and as a transient,
   * prefixed with the files it is about. */
  function fail(what, e) {
    const message = e && e.message ? e.message : String(e);
    api.lastError = what ? `${what}: ${message}` : message;
    hooks.showTransient(new Error(api.lastError));
    setNote(api.lastError);
  }

  /** Imports `armText` (with `handText` mounted when given) into the demo; `what` names the
   * files (`arm.urdf + hand.urdf`), which every error repeats. */
  function importUrdf(armText, options, what) {
    api.lastError = null;
    try {
      demo.loadUrdf(armText, options);
    } catch (e) {
      fail(what, e);
      return false;
    }
    api.loaded = what;
    hooks.modelChanged();
    describe(what);
    return true;
  }

  function optionsFromForm() {
    const options = {};
    const tips = form.tips.value.split(',').map((t) => t.trim()).filter(Boolean);
    if (tips.length) options.tips = tips;
    const range = Number(form.range.value);
    if (form.range.value !== '') options.continuousRangeDeg = range;
    if (form.hand.value) {
      const mount = form.mount.value.split(',').map((v) => Number(v.trim()));
      if (mount.length !== 6 || mount.some((v) => !Number.isFinite(v))) {
        throw new Error('mount: six numbers x, y, z (mm), roll, pitch, yaw (degrees), comma-separated');
      }
      if (!form.at.value.trim()) throw new Error('at link: the arm link the hand is mounted on');
      options.attach = { urdf: urdfs.get(form.hand.value), at: form.at.value.trim(), mount };
    }
    return options;
  }

  /** Reads picked or dropped files: URDFs kept by name, STLs into the mesh library. */
  async function addFiles(files) {
    const list = [...files];
    let stl = 0, bad = [];
    for (const f of list) {
      const lower = f.name.toLowerCase();
      if (lower.endsWith('.stl')) {
        try {
          demo.addMesh(f.name, new Uint8Array(await f.arrayBuffer()));
          stl++;
        } catch (e) {
          bad.push(e && e.message ? e.message : String(e));
        }
      } else if (lower.endsWith('.urdf') || lower.endsWith('.xml')) {
        urdfs.set(f.name, await f.text());
      } else {
        bad.push(`${f.name}: not a URDF or STL file`);
      }
    }
    refreshForm();
    const newUrdfs = list.filter((f) => /\.(urdf|xml)$/i.test(f.name));
    if (newUrdfs.length === 1) {
      // One robot file: import it as it is (a hand to mount on it is then chosen in the form).
      form.arm.value = newUrdfs[0].name;
      form.hand.value = '';
      importUrdf(urdfs.get(newUrdfs[0].name), optionsFromForm(), newUrdfs[0].name);
    } else if (newUrdfs.length === 0 && api.loaded) {
      describe(api.loaded);
    } else {
      setNote(`${urdfs.size} URDF file${urdfs.size === 1 ? '' : 's'}, ${demo.meshCount()} meshes loaded: choose the robot (and a hand to mount), then Import.`);
    }
    if (bad.length) {
      hooks.showTransient(new Error(bad.join('\n')));
      api.lastError = bad.join('\n');
    }
  }

  form.addEventListener('submit', (ev) => {
    ev.preventDefault();
    const arm = form.arm.value;
    const what = form.hand.value ? `${arm} + ${form.hand.value}` : arm;
    try {
      if (!arm) throw new Error('choose the robot URDF');
      importUrdf(urdfs.get(arm), optionsFromForm(), what);
    } catch (e) {
      // A form error (a bad mount, no link) replaces an older error in the note.
      fail(what, e);
    }
  });

  $('robot-files').addEventListener('change', (ev) => {
    const input = /** @type {HTMLInputElement} */ (ev.target);
    addFiles(input.files).finally(() => { input.value = ''; });
  });
  // Files dropped anywhere on the page.
  const drop = $('robot-drop');
  window.addEventListener('dragover', (ev) => {
    if (ev.dataTransfer && [...ev.dataTransfer.types].includes('Files')) {
      ev.preventDefault();
      drop.classList.add('over');
    }
  });
  window.addEventListener('dragleave', () => drop.classList.remove('over'));
  window.addEventListener('drop', (ev) => {
    if (!ev.dataTransfer || ev.dataTransfer.files.length === 0) return;
    ev.preventDefault();
    drop.classList.remove('over');
    addFiles(ev.dataTransfer.files);
  });

  async function fetchText(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
    return r.text();
  }

  /** Loads a built-in example: its URDFs, then every mesh its links name. */
  async function loadExample(name) {
    api.busy = true;
    try {
      if (name === 'rx90-mai') {
        // The paper's robot, with its opening scene (the box of the page's first view).
        demo.loadModel(new (await import('./pkg/graspik.js')).Model().toJson());
        demo.resetScene();
        api.loaded = 'Stäubli RX90 + MA-I';
        hooks.modelChanged();
        describe(api.loaded);
        return true;
      }
      const ex = EXAMPLES[name];
      const [arm, hand] = await Promise.all([fetchText(ex.arm), fetchText(ex.hand)]);
      const ok = importUrdf(arm, {
        continuousRangeDeg: ex.continuousRangeDeg,
        attach: { urdf: hand, at: ex.attach.at, mount: ex.attach.mount },
      }, 'UR5 + Allegro');
      if (!ok) return false;
      const wanted = demo.missingMeshes().map(fileName);
      await Promise.all(wanted.map(async (f) => {
        const r = await fetch(ex.meshDir + f);
        if (r.ok) demo.addMesh(f, new Uint8Array(await r.arrayBuffer()));
      }));
      describe('UR5 + Allegro');
      return true;
    } catch (e) {
      fail(name, e);
      return false;
    } finally {
      api.busy = false;
    }
  }

  $('robot-load-example').addEventListener('click', () => loadExample($('robot-example').value));
  api.loadExample = loadExample;
  api.addFiles = addFiles;
  return api;
}
