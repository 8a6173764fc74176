//! Tennis (Activision, 1981).
//! Games: 0xC5 (player), 0xC6; points in the game: 0xC7, 0xC8. The reward is the change
//! in the points difference, else in the games difference. Over when a side has 6 games
//! and leads by 2, or has 7. No lives. Modes 0, 2 in 0x80.

use super::prelude::*;

/// Facts and rules.
pub const SPEC: GameSpec = GameSpec {
    name: "tennis",
    md5_hex: "42cdd6a9e42a3639e190722b8ea3fc51",
    minimal_actions: &actions([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17]),
    modes: &[0, 2],
    difficulties: &[0, 1, 2, 3],
    initial: State::ZERO,
    lives_at_end: LivesAtEnd::Kept,
    mode_select: ModeSelect::ram(0x80, 2),
    step,
    ..GameSpec::BASE
};

const POINTS_LEAD: usize = 0;
const GAMES_LEAD: usize = 1;

fn step(s: &mut State, m: &Memory) {
    let (my_games, their_games) = (m.int(0xC5), m.int(0xC6));
    let (my_points, their_points) = (m.int(0xC7), m.int(0xC8));
    let games_lead = my_games - their_games;
    let points_lead = my_points - their_points;
    s.reward = if s.memo[POINTS_LEAD] != points_lead {
        points_lead - s.memo[POINTS_LEAD]
    } else if s.memo[GAMES_LEAD] != games_lead {
        games_lead - s.memo[GAMES_LEAD]
    } else {
        0
    };
    s.memo[POINTS_LEAD] = points_lead;
    s.memo[GAMES_LEAD] = games_lead;
    s.terminal = (my_points >= 6 && points_lead >= 2)
        || (their_points >= 6 && -points_lead >= 2)
        || my_points == 7
        || their_points == 7;
}
