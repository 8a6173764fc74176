//! Catch, our own game (`fixtures/roms/catch.asm`, 4K, NTSC). Joystick; three lives.
//!
//! A ball falls from a random column; LEFT and RIGHT move a basket along the bottom. A
//! catch scores one point; the third miss ends the game, and so does a score of 99. The
//! ball speeds up every ten points. ALE does not know this game, so its facts are ours:
//! the minimal set is NOOP, RIGHT and LEFT; one mode, one difficulty; Stella's default
//! display window (lines 34..244, which hold all 192 visible lines).
//!
//! RAM (CPU addresses): score in one decimal byte at 0xBA; the game is over when 0xA3 is
//! non-zero; spare misses in 0xBB (lives = value + 1). These are Seaquest's addresses,
//! chosen so that ALE, which only runs ROMs it knows, scores the ROM saved as
//! `seaquest.bin` exactly as these rules do (Seaquest's upper score bytes 0xB9 and 0xB8
//! stay 0). The parity suite relies on that.

use super::prelude::*;

/// MD5 of `fixtures/roms/catch.bin`.
const MD5: &str = "23e13c361719c3f3670ae8a512a49143";

const SCORE: u8 = 0xBA;
const GAME_OVER: u8 = 0xA3;
const SPARE_MISSES: u8 = 0xBB;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "catch",
    md5_hex: MD5,
    minimal_actions: &[Action::Noop, Action::Right, Action::Left],
    initial: State::lives(3),
    step,
    ..GameSpec::BASE
};

fn step(s: &mut State, m: &Memory) {
    s.score_to(m.bcd(SCORE));
    s.terminal = m.byte(GAME_OVER) != 0;
    s.lives = m.int(SPARE_MISSES) + 1;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ale::env::Config;
    use crate::ale::games::Game;
    use crate::ale::load::Rom;
    use crate::emu::cart::{Scheme, detect};
    use crate::util::md5::md5;

    const ROM: &[u8] = include_bytes!("../../../../fixtures/roms/catch.bin");

    #[test]
    fn md5_and_scheme_are_those_of_the_committed_rom() {
        assert_eq!(md5(ROM), SPEC.md5());
        assert_eq!(ROM.len(), 4096);
        assert_eq!(detect(ROM, &md5(ROM)), Ok(Scheme::Rom4K));
        let ids: Vec<u8> = SPEC.minimal_actions.iter().map(|a| a.id()).collect();
        assert_eq!(ids, [0, 3, 4]);
        assert_eq!(Game::Catch.spec().name, "catch");
        assert!(!SPEC.uses_paddles());
    }

    #[test]
    fn score_lives_and_end() {
        let mut g = Game::Catch.rules();
        assert_eq!(g.lives(), 3);
        let mut ram = [0u8; 128];
        ram[0x3B] = 2; // 0xBB: two spare misses
        ram[0x3A] = 0x09; // 0xBA: 9
        g.step_ram(&ram);
        assert_eq!((g.reward(), g.lives(), g.is_terminal()), (9, 3, false));
        ram[0x3A] = 0x10; // 10: one more point
        ram[0x3B] = 0;
        g.step_ram(&ram);
        assert_eq!((g.reward(), g.lives()), (1, 1));
        g.step_ram(&ram);
        assert_eq!(g.reward(), 0);
        ram[0x23] = 1; // 0xA3: game over
        g.step_ram(&ram);
        assert!(g.is_terminal());
        assert_eq!(g.lives(), 0);
        g.reset();
        assert_eq!(g, Game::Catch.rules());
    }

    #[test]
    fn agrees_with_seaquest_rules_on_catch_ram() {
        // What the parity fixture relies on: on any RAM whose 0xB8 and 0xB9 are 0 (as
        // Catch leaves them), Seaquest's rules and ours say the same.
        let mut ours = Game::Catch.rules();
        let mut theirs = Game::Seaquest.rules();
        let mut ram = [0u8; 128];
        for (i, &(score, over, spare)) in [
            (0x00, 0, 2),
            (0x01, 0, 2),
            (0x01, 0, 1),
            (0x19, 0, 1),
            (0x20, 0, 0),
            (0x20, 1, 0),
        ]
        .iter()
        .enumerate()
        {
            ram[0x3A] = score;
            ram[0x23] = over;
            ram[0x3B] = spare;
            ours.step_ram(&ram);
            theirs.step_ram(&ram);
            let got = (ours.reward(), ours.is_terminal(), ours.lives());
            let want = (theirs.reward(), theirs.is_terminal(), theirs.lives());
            assert_eq!(got, want, "step {i}");
        }
    }

    #[test]
    fn identified_after_ales_own_games() {
        let catch = md5(ROM);
        let id = |stem: &str, md5: &[u8; 16]| Game::identify(stem, md5).map(|i| i.game);
        assert_eq!(id("catch", &catch), Some(Game::Catch));
        assert_eq!(id("anything", &catch), Some(Game::Catch));
        assert_eq!(id("Catch", &[0; 16]), Some(Game::Catch));
        // Saved under an ALE game's name it is that game, as in ALE.
        assert_eq!(id("seaquest", &catch), Some(Game::Seaquest));
        assert_eq!(Game::from_name("catch"), Some(Game::Catch));
        assert!(!Game::ALL.contains(&Game::Catch));
    }

    /// Moves the basket's centre towards the ball's (RAM 0x82 ball x, 0x85 basket x).
    fn tracker(ram: &[u8; 128]) -> Action {
        let ball = i32::from(ram[0x02]) + 4;
        let basket = i32::from(ram[0x05]) + 16;
        if basket < ball - 2 {
            Action::Right
        } else if basket > ball + 2 {
            Action::Left
        } else {
            Action::Noop
        }
    }

    #[test]
    fn the_rom_plays_by_these_rules() {
        let config = Config {
            frame_skip: 4,
            repeat_action_probability: 0.0,
            ..Config::default()
        };
        let mut env = Rom::identify(ROM, "catch").unwrap().env(config).unwrap();
        assert_eq!(env.game(), Game::Catch);
        assert_eq!(env.lives(), 3);

        // Tracking the ball catches the first ten without a miss.
        let mut score = 0;
        while score < 10 {
            let a = tracker(env.ram());
            score += env.act(a);
            assert_eq!(env.lives(), 3, "a miss at score {score}");
            assert!(env.episode_frame_number() < 10_000);
        }
        assert_eq!(score, 10);

        // Standing still from there misses: three misses end the game.
        let mut lives_seen = [false; 4];
        while !env.game_over() {
            score += env.act(Action::Noop);
            lives_seen[env.lives() as usize] = true;
            assert!(env.episode_frame_number() < 20_000);
        }
        assert_eq!(lives_seen, [true, true, true, true]);
        assert_eq!(env.lives(), 0);
        assert!(env.ram()[0x23] != 0);
        assert_eq!(
            i32::from(env.ram()[0x3A] >> 4) * 10 + i32::from(env.ram()[0x3A] & 15),
            score
        );

        // A reset starts a fresh game.
        env.reset().unwrap();
        assert_eq!((env.lives(), env.game_over()), (3, false));
        assert_eq!(env.ram()[0x3A], 0);
    }
}
