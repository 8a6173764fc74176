//! Golden suite: our emulator and ALE layer against ale-py 0.12.1, step for step.
//!
//! `fixtures/ale/golden/GAME.SEQ.{actions,digest}` hold, for each of ALE's 104
//! single-player games, a sequence of held random actions at frame skip 1 and one at
//! frame skip 4 (through a game over and a reset where random play reaches one; the
//! paper's seven games: 3,000 and 5,000 steps, the others 1,500 and up to 4,000 cut 150
//! steps after the first game over), and for games with modes or difficulties one more
//! at frame skip 4 in the last mode and difficulty (`fs4m<mode>d<difficulty>`), with
//! ale-py's per-step digest: FNV-1a 64 of the screen (all `Display.Height` lines) and of
//! the RAM, reward, game_over, lives and episode frame number (format in
//! `fixtures/ale/README.md`). Every field of every step must match.
//!
//! ROMs come from `ATARI_ROM_DIR` (ale-py's `roms` directory). On a mismatch the test
//! names game, step and field; when a Python with ale-py is at hand (`ALE_PYTHON`, else
//! `.venv/bin/python`, else `python3`) it also re-records the sequence with
//! `fixtures/ale/record.py` and names the first differing pixel or byte.
//!
//! Each game's `fs1` and `fs4` sequences run a second time with the frames nobody looks
//! at left undrawn ([`Env::act_drawing_last`]): at frame skip 4 the `act`s draw their
//! last 0, 1 or 2 frames in turn (a RAM-only agent, DQN's phi, Nature's max-pool), at
//! frame skip 1 only the last two of every four frames are drawn, as an agent with its
//! own frame skip of 4 and a max-pool asks. Every RAM, reward, game-over, lives and
//! frame-number field must still match ale-py's, and so must every screen drawn and the
//! screen of every frame a game ends on.
//!
//! `record_is_byte_identical_to_ale_py` runs `std-host record`'s code and `record.py`
//! on the `unseen` sequences and compares the two trace files byte for byte.

use dqn_core::ale::Rom;
use dqn_core::ale::action::Action;
use dqn_core::ale::env::{Config, Env};
use dqn_core::ale::machine::Machine;
use dqn_tests::{is_ci, workspace_root};
use std::path::{Path, PathBuf};
use std::process::Command;
use std_host::record::{first_difference, read_actions, record};

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(FNV_OFFSET, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(FNV_PRIME)
    })
}

/// One step of an ALE digest v1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct StepDigest {
    screen: u64,
    ram: u64,
    reward: i32,
    game_over: u8,
    lives: i32,
    frame: u32,
}

const RECORD_BYTES: usize = 8 + 8 + 4 + 1 + 4 + 4;

fn read_digest(path: &Path) -> (u32, Vec<StepDigest>) {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        data.len() >= 20 && &data[..8] == b"ALEDIGST",
        "{}: not an ALE digest",
        path.display()
    );
    let word = |at: usize| u32::from_le_bytes(data[at..at + 4].try_into().unwrap());
    assert_eq!(word(8), 1, "{}: digest version", path.display());
    let (steps, frame_skip) = (word(12) as usize, word(16));
    assert_eq!(
        data.len(),
        20 + steps * RECORD_BYTES,
        "{}: truncated digest",
        path.display()
    );
    let records = data[20..]
        .chunks_exact(RECORD_BYTES)
        .map(|r| StepDigest {
            screen: u64::from_le_bytes(r[0..8].try_into().unwrap()),
            ram: u64::from_le_bytes(r[8..16].try_into().unwrap()),
            reward: i32::from_le_bytes(r[16..20].try_into().unwrap()),
            game_over: r[20],
            lives: i32::from_le_bytes(r[21..25].try_into().unwrap()),
            frame: u32::from_le_bytes(r[25..29].try_into().unwrap()),
        })
        .collect();
    (frame_skip, records)
}

fn rom_dir() -> Option<PathBuf> {
    dqn_tests::rom_dir("ale_parity")
}

fn fixture(set: &str, game: &str, seq: &str, ext: &str) -> PathBuf {
    workspace_root().join(format!("fixtures/ale/{set}/{game}.{seq}.{ext}"))
}

fn config(frame_skip: u32) -> Config {
    Config {
        frame_skip,
        repeat_action_probability: 0.0,
        ..Config::default()
    }
}

/// Mode and difficulty of a sequence named `fs4m<mode>d<difficulty>` (either part may be
/// missing); `None` for the default sequences.
fn mode_and_difficulty(seq: &str) -> (Option<u32>, Option<u32>) {
    let rest = seq.trim_start_matches("fs1").trim_start_matches("fs4");
    let (mode, diff) = match rest.find('d') {
        Some(at) => (&rest[..at], Some(&rest[at + 1..])),
        None => (rest, None),
    };
    let mode = mode
        .strip_prefix('m')
        .map(|m| m.parse().expect("mode in sequence name"));
    let diff = diff.map(|d| d.parse().expect("difficulty in sequence name"));
    (mode, diff)
}

fn step_digest<M: Machine>(env: &Env<M>, reward: i32) -> StepDigest {
    StepDigest {
        screen: fnv1a64(env.screen()),
        ram: fnv1a64(env.ram()),
        reward,
        game_over: u8::from(env.game_over()),
        lives: env.lives(),
        frame: env.episode_frame_number() as u32,
    }
}

/// A Python that can import ale_py, if any.
fn ale_python() -> Option<String> {
    let mut candidates = Vec::new();
    if let Ok(p) = std::env::var("ALE_PYTHON") {
        candidates.push(p);
    }
    candidates.push(
        workspace_root()
            .join(".venv/bin/python")
            .display()
            .to_string(),
    );
    candidates.push("python3".into());
    candidates.into_iter().find(|py| {
        Command::new(py)
            .args(["-c", "import ale_py"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// ale-py's trace of a sequence, recorded now with `fixtures/ale/record.py`.
fn ale_py_trace(
    python: &str,
    rom: &Path,
    actions: &Path,
    frame_skip: u32,
    seq: &str,
) -> Result<Vec<u8>, String> {
    let (mode, difficulty) = mode_and_difficulty(seq);
    let mut extra = Vec::new();
    if let Some(m) = mode {
        extra.extend(["--mode".to_string(), m.to_string()]);
    }
    if let Some(d) = difficulty {
        extra.extend(["--difficulty".to_string(), d.to_string()]);
    }
    let out = std::env::temp_dir().join(format!(
        "ale_parity_{}_{}.trace",
        std::process::id(),
        actions.file_name().unwrap().to_string_lossy()
    ));
    let status = Command::new(python)
        .arg(workspace_root().join("fixtures/ale/record.py"))
        .arg("--rom")
        .arg(rom)
        .arg("--actions")
        .arg(actions)
        .arg("--out")
        .arg(&out)
        .arg("--frame-skip")
        .arg(frame_skip.to_string())
        .args(&extra)
        .output()
        .map_err(|e| format!("cannot run {python}: {e}"))?;
    if !status.status.success() {
        return Err(format!(
            "record.py failed: {}",
            String::from_utf8_lossy(&status.stderr)
        ));
    }
    let bytes = std::fs::read(&out).map_err(|e| e.to_string());
    let _ = std::fs::remove_file(&out);
    bytes
}

/// The environment a sequence runs in: ale-py's `loadROM`, and for a mode or difficulty
/// `setMode`/`setDifficulty` and one `reset_game`, as `fixtures/ale/aletrace.py` does.
fn sequence_env<'r>(
    rom_bytes: &'r [u8],
    game: &str,
    frame_skip: u32,
    seq: &str,
) -> Result<Env<dqn_core::emu::console::Console<'r>>, String> {
    let (mode, difficulty) = mode_and_difficulty(seq);
    let config = Config {
        mode,
        difficulty,
        ..config(frame_skip)
    };
    let mut env = Rom::identify(rom_bytes, game)
        .and_then(|r| r.env(config))
        .map_err(|e| format!("{game}: {e}"))?;
    if mode.is_some() || difficulty.is_some() {
        env.reset().map_err(|e| format!("{game}: reset: {e}"))?;
    }
    Ok(env)
}

/// Our trace of a sequence, as `std-host record` writes it.
fn our_trace(
    rom_bytes: &[u8],
    game: &str,
    actions: &[Action],
    frame_skip: u32,
    seq: &str,
) -> Vec<u8> {
    let mut env = sequence_env(rom_bytes, game, frame_skip, seq).unwrap_or_else(|e| panic!("{e}"));
    record(&mut env, actions)
}

/// Runs one golden sequence of `fixture_game` with the ROM at `rom_path` loaded as
/// `game` (the name ALE identifies it by; the file's stem must be a name ALE knows, for
/// the re-recording on a mismatch); returns a description of the first mismatch.
fn check_sequence(
    rom_path: &Path,
    game: &str,
    fixture_game: &str,
    seq: &str,
) -> Result<usize, String> {
    let rom = std::fs::read(rom_path).map_err(|e| format!("{}: {e}", rom_path.display()))?;
    let actions_path = fixture("golden", fixture_game, seq, "actions");
    let actions = read_actions(&actions_path).map_err(|e| e.report())?;
    let (frame_skip, expected) = read_digest(&fixture("golden", fixture_game, seq, "digest"));
    assert_eq!(
        expected.len(),
        actions.len(),
        "{game}.{seq}: actions and digest lengths"
    );
    let mut env = sequence_env(&rom, game, frame_skip, seq)?;
    for (step, (&action, want)) in actions.iter().zip(&expected).enumerate() {
        let reward = env.act(action);
        let got = step_digest(&env, reward);
        if got != *want {
            let mut fields = Vec::new();
            for (name, differs) in [
                ("screen", got.screen != want.screen),
                ("ram", got.ram != want.ram),
                ("reward", got.reward != want.reward),
                ("game_over", got.game_over != want.game_over),
                ("lives", got.lives != want.lives),
                ("frame number", got.frame != want.frame),
            ] {
                if differs {
                    fields.push(name);
                }
            }
            let mut msg = format!(
                "{fixture_game}.{seq} as {game} (frame skip {frame_skip}) step {step}: {} differ (ours {got:?}, ale-py {want:?})",
                fields.join(", ")
            );
            match ale_python() {
                Some(py) => match ale_py_trace(&py, rom_path, &actions_path, frame_skip, seq) {
                    Ok(theirs) => {
                        let ours = our_trace(&rom, game, &actions, frame_skip, seq);
                        if let Some(d) = first_difference(&ours, &theirs) {
                            msg.push_str(&format!("; first difference in the full traces: {d}"));
                        }
                    }
                    Err(e) => msg.push_str(&format!("; could not re-record with ale-py: {e}")),
                },
                None => msg.push_str(
                    "; for the first differing pixel, install ale-py (ALE_PYTHON) or run fixtures/ale/record.py and std-host record, then fixtures/ale/show_diff.py",
                ),
            }
            return Err(msg);
        }
        if env.game_over() {
            env.reset().map_err(|e| format!("{game}: reset: {e}"))?;
        }
    }
    Ok(actions.len())
}

/// [`check_sequence`] with the frames nobody looks at undrawn (see the module doc). The
/// screen is compared after every `act` that drew its last frame, and at every game over.
fn check_sequence_undrawn(rom_path: &Path, game: &str, seq: &str) -> Result<usize, String> {
    let rom = std::fs::read(rom_path).map_err(|e| format!("{}: {e}", rom_path.display()))?;
    let actions = read_actions(&fixture("golden", game, seq, "actions")).map_err(|e| e.report())?;
    let (frame_skip, expected) = read_digest(&fixture("golden", game, seq, "digest"));
    let mut env = sequence_env(&rom, game, frame_skip, seq)?;
    let mut into_episode = 0usize;
    for (step, (&action, want)) in actions.iter().zip(&expected).enumerate() {
        let drawn = if frame_skip == 1 {
            u32::from(into_episode % 4 >= 2)
        } else {
            (step % 3) as u32
        };
        let reward = env.act_drawing_last(action, drawn);
        into_episode += 1;
        let seen = drawn > 0 || env.game_over();
        let mut got = step_digest(&env, reward);
        if !seen {
            got.screen = want.screen;
        }
        if got != *want {
            return Err(format!(
                "{game}.{seq} drawing the last {drawn} frames, step {step}: ours {got:?}, \
                 ale-py {want:?} (the same sequence drawing every frame matches, or its own \
                 failure is above)"
            ));
        }
        if env.game_over() {
            env.reset().map_err(|e| format!("{game}: reset: {e}"))?;
            into_episode = 0;
        }
    }
    Ok(actions.len())
}

/// The golden sequences of `game`: `fs1`, `fs4`, then any mode sequences.
fn sequences(game: &str) -> Vec<String> {
    let dir = workspace_root().join("fixtures/ale/golden");
    let prefix = format!("{game}.");
    let mut seqs: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            let seq = name.strip_prefix(&prefix)?.strip_suffix(".actions")?;
            Some(seq.to_string())
        })
        .collect();
    seqs.sort();
    assert!(
        seqs.iter().any(|s| s == "fs1") && seqs.iter().any(|s| s == "fs4"),
        "{game}: fixtures/ale/golden lacks its fs1 and fs4 sequences"
    );
    seqs
}

fn check_game(game: &str) {
    let Some(dir) = rom_dir() else { return };
    let mut failures = Vec::new();
    let rom_path = dir.join(format!("{game}.bin"));
    for seq in &sequences(game) {
        let seq = seq.as_str();
        match check_sequence(&rom_path, game, game, seq) {
            Ok(steps) => println!("{game}.{seq}: {steps} steps match ale-py"),
            Err(e) => failures.push(e),
        }
        if seq == "fs1" || seq == "fs4" {
            match check_sequence_undrawn(&rom_path, game, seq) {
                Ok(steps) => println!("{game}.{seq}: {steps} steps match ale-py, frames undrawn"),
                Err(e) => failures.push(e),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// One test per game, in ALE's table order.
macro_rules! parity {
    ($($(#[$attr:meta])* $game:ident,)*) => {
        $(
            #[test]
            #[cfg_attr(
                no_atari_roms,
                ignore = "needs the Atari ROMs: set ATARI_ROM_DIR or pip install ale-py==0.12.1 into .venv"
            )]
            $(#[$attr])*
            fn $game() {
                check_game(stringify!($game));
            }
        )*

        /// Every ALE game has its test above (the list is the core's `Game::ALL`).
        #[test]
        fn every_game_has_a_parity_test() {
            let tested = [$(stringify!($game)),*];
            let all: Vec<&str> = dqn_core::ale::Game::ALL.iter().map(|g| g.name()).collect();
            assert_eq!(tested.as_slice(), all.as_slice());
        }
    };
}

parity! {
    adventure,
    air_raid,
    alien,
    amidar,
    assault,
    asterix,
    asteroids,
    atlantis,
    atlantis2,
    backgammon,
    bank_heist,
    basic_math,
    battle_zone,
    beam_rider,
    berzerk,
    blackjack,
    bowling,
    boxing,
    breakout,
    carnival,
    casino,
    centipede,
    chopper_command,
    crazy_climber,
    crossbow,
    darkchambers,
    defender,
    demon_attack,
    donkey_kong,
    double_dunk,
    earthworld,
    elevator_action,
    enduro,
    entombed,
    et,
    fishing_derby,
    flag_capture,
    freeway,
    frogger,
    frostbite,
    galaxian,
    gopher,
    gravitar,
    hangman,
    haunted_house,
    hero,
    human_cannonball,
    ice_hockey,
    jamesbond,
    journey_escape,
    kaboom,
    kangaroo,
    keystone_kapers,
    king_kong,
    klax,
    koolaid,
    krull,
    kung_fu_master,
    laser_gates,
    lost_luggage,
    mario_bros,
    miniature_golf,
    montezuma_revenge,
    mr_do,
    ms_pacman,
    name_this_game,
    othello,
    pacman,
    phoenix,
    pitfall,
    pitfall2,
    pong,
    pooyan,
    private_eye,
    qbert,
    riverraid,
    road_runner,
    robotank,
    seaquest,
    sir_lancelot,
    skiing,
    solaris,
    space_invaders,
    space_war,
    star_gunner,
    superman,
    surround,
    tennis,
    tetris,
    tic_tac_toe_3d,
    time_pilot,
    trondead,
    turmoil,
    tutankham,
    up_n_down,
    venture,
    video_checkers,
    video_chess,
    video_cube,
    video_pinball,
    wizard_of_wor,
    word_zapper,
    yars_revenge,
    zaxxon,
}

/// Our own game, Catch (`fixtures/roms/catch.bin`, so no `ATARI_ROM_DIR` needed). ale-py
/// only runs ROMs it knows, so `fixtures/roms/make_parity_fixture.py` recorded it saved
/// as `seaquest.bin`, under Seaquest's rules, which read the bytes where Catch keeps
/// its score, game-over flag and spare lives. We replay it the same way, and as our own
/// `catch`, whose rules must read the same rewards, game overs and lives from it.
#[test]
fn catch() {
    let rom = workspace_root().join("fixtures/roms/catch.bin");
    // Under ALE's name, for the re-recording with ale-py on a mismatch.
    let dir = std::env::temp_dir().join(format!("ale_parity_catch_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let as_seaquest = dir.join("seaquest.bin");
    std::fs::copy(&rom, &as_seaquest).unwrap_or_else(|e| panic!("{}: {e}", rom.display()));
    let mut failures = Vec::new();
    for identity in ["seaquest", "catch"] {
        for seq in ["fs1", "fs4"] {
            match check_sequence(&as_seaquest, identity, "catch", seq) {
                Ok(steps) => println!("catch.{seq} as {identity}: {steps} steps match ale-py"),
                Err(e) => failures.push(e),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
#[cfg_attr(
    no_atari_roms,
    ignore = "needs the Atari ROMs: set ATARI_ROM_DIR or pip install ale-py==0.12.1 into .venv"
)]
fn record_is_byte_identical_to_ale_py() {
    let Some(dir) = rom_dir() else { return };
    let Some(python) = ale_python() else {
        let msg = "record_is_byte_identical_to_ale_py: no Python with ale-py (set ALE_PYTHON)";
        if is_ci() {
            panic!("{msg}; CI=true, so this is a failure");
        }
        eprintln!("NOTICE: {msg}; the byte-identity check did NOT run.");
        return;
    };
    let unseen = workspace_root().join("fixtures/ale/unseen");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&unseen)
        .unwrap_or_else(|e| panic!("{}: {e}", unseen.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "actions"))
        .collect();
    entries.sort();
    assert!(
        !entries.is_empty(),
        "no unseen sequences in {}",
        unseen.display()
    );
    let mut failures = Vec::new();
    for actions_path in entries {
        let name = actions_path
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let game = name.split('.').next().unwrap().to_string();
        let (frame_skip, digest) = read_digest(&actions_path.with_extension("digest"));
        let rom_path = dir.join(format!("{game}.bin"));
        let rom =
            std::fs::read(&rom_path).unwrap_or_else(|e| panic!("{}: {e}", rom_path.display()));
        let actions = read_actions(&actions_path).unwrap();
        let ours = our_trace(&rom, &game, &actions, frame_skip, "u");
        let theirs = ale_py_trace(&python, &rom_path, &actions_path, frame_skip, "u").unwrap();
        match first_difference(&ours, &theirs) {
            None => println!(
                "{name}: {} steps, {} trace bytes identical",
                digest.len(),
                ours.len()
            ),
            Some(d) => failures.push(format!("{name}: {d}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `std-host record` itself against ale-py's `record.py`, where the trace differs from
/// the 210-line default: a game in a mode and difficulty (set, then one reset, as
/// ale-py), and a screen taller than 210 lines.
#[test]
#[cfg_attr(
    no_atari_roms,
    ignore = "needs the Atari ROMs: set ATARI_ROM_DIR or pip install ale-py==0.12.1 into .venv"
)]
fn record_command_matches_ale_py_in_a_mode_and_on_a_tall_screen() {
    let Some(dir) = rom_dir() else { return };
    let Some(python) = ale_python() else {
        assert!(
            !is_ci(),
            "no Python with ale-py (set ALE_PYTHON); CI=true, so this is a failure"
        );
        eprintln!("NOTICE: no Python with ale-py (set ALE_PYTHON); the check did NOT run.");
        return;
    };
    let tmp = std::env::temp_dir().join(format!("ale_parity_record_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // 300 pseudo-random actions among the first 6 ids.
    let mut x = 12345u32;
    let ids: Vec<String> = (0..300)
        .map(|_| {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            ((x >> 16) % 6).to_string()
        })
        .collect();
    let actions = tmp.join("actions.txt");
    std::fs::write(&actions, ids.join(" ")).unwrap();
    for (game, mode, difficulty) in [("space_invaders", Some(3), Some(1)), ("pooyan", None, None)] {
        let out = tmp.join(format!("{game}.trace"));
        std_host::record::run(std_host::record::RecordArgs {
            rom: game.to_string(),
            force_game: false,
            actions: actions.clone(),
            out: out.clone(),
            frame_skip: 4,
            variant: std_host::args::GameVariant { mode, difficulty },
        })
        .unwrap_or_else(|e| panic!("{game}: record: {}", e.report()));
        let ours = std::fs::read(&out).unwrap();
        let seq = match (mode, difficulty) {
            (Some(m), Some(d)) => format!("fs4m{m}d{d}"),
            _ => "u".to_string(),
        };
        let theirs =
            ale_py_trace(&python, &dir.join(format!("{game}.bin")), &actions, 4, &seq).unwrap();
        if let Some(d) = first_difference(&ours, &theirs) {
            panic!("{game} (mode {mode:?}, difficulty {difficulty:?}): {d}");
        }
        println!(
            "{game} (mode {mode:?}, difficulty {difficulty:?}): {} trace bytes identical",
            ours.len()
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
