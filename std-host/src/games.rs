//! `std-host games`: every game the core runs, with what a user picks by: its ROM name
//! and Gymnasium id (both resolve wherever a game name is taken), the minimal action
//! set's size, the modes and difficulties (default first), and the controller.

use clap::Args;
use dqn_core::ale::Game;
use dqn_core::ale::games::MULTI_AGENT_ONLY;

/// Lists the supported games.
#[derive(Args, Debug)]
pub struct GamesArgs {
    /// One JSON object per line instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// ale-py's Gymnasium id of a ROM name: `str.title()` without the underscores, under
/// `ALE/`, version 5 (`tic_tac_toe_3d` -> `ALE/TicTacToe3D-v5`).
pub fn gymnasium_id(name: &str) -> String {
    let mut id = String::from("ALE/");
    let mut after_letter = false;
    for c in name.chars() {
        if c == '_' {
            after_letter = false;
            continue;
        }
        id.push(if after_letter {
            c.to_ascii_lowercase()
        } else {
            c.to_ascii_uppercase()
        });
        after_letter = c.is_ascii_alphabetic();
    }
    id.push_str("-v5");
    id
}

/// A list as `a, b, c`, or `a..b (n)` for a long contiguous run.
fn list(values: &[u32]) -> String {
    let contiguous = values.windows(2).all(|w| w[1] == w[0] + 1);
    match values {
        [first, .., last] if values.len() > 6 && contiguous => {
            format!("{first}..{last} ({})", values.len())
        }
        _ if values.len() > 8 => format!(
            "{}, ... ({})",
            values[..6]
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            values.len()
        ),
        _ => values
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn controller(game: Game) -> &'static str {
    if game.spec().uses_paddles() {
        "paddles"
    } else {
        "joystick"
    }
}

/// The listing `std-host games` prints.
pub fn listing(json: bool) -> String {
    let mut out = String::new();
    if !json {
        out.push_str(&format!(
            "{:<18} {:<26} {:>7}  {:<9} {:<28} {}\n",
            "game", "gymnasium id", "actions", "input", "modes (default first)", "difficulties"
        ));
    }
    for game in Game::every() {
        let spec = game.spec();
        let own = Game::OURS.contains(&game);
        let gym = if own {
            "-".to_string()
        } else {
            gymnasium_id(spec.name)
        };
        if json {
            let nums = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(",");
            out.push_str(&format!(
                "{{\"game\":\"{}\",\"gymnasium_id\":{},\"actions\":{},\"controller\":\"{}\",\
                 \"modes\":[{}],\"default_mode\":{},\"difficulties\":[{}],\
                 \"default_difficulty\":{},\"ale\":{}}}\n",
                spec.name,
                if own {
                    "null".to_string()
                } else {
                    format!("\"{gym}\"")
                },
                spec.minimal_actions.len(),
                controller(game),
                nums(spec.modes),
                spec.default_mode(),
                nums(spec.difficulties),
                spec.default_difficulty(),
                !own
            ));
        } else {
            out.push_str(&format!(
                "{:<18} {:<26} {:>7}  {:<9} {:<28} {}\n",
                spec.name,
                gym,
                spec.minimal_actions.len(),
                controller(game),
                list(spec.modes),
                list(spec.difficulties)
            ));
        }
    }
    if !json {
        out.push_str(&format!(
            "\n{} ALE games and {} of our own. Not here: {} (ALE plays them only with two \
             or more players).\n",
            Game::ALL.len(),
            Game::OURS.len(),
            MULTI_AGENT_ONLY.join(", ")
        ));
    }
    out
}

pub fn run(args: GamesArgs) -> std_host::error::Result<()> {
    print!("{}", listing(args.json));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gymnasium_ids_are_ale_pys() {
        assert_eq!(gymnasium_id("montezuma_revenge"), "ALE/MontezumaRevenge-v5");
        assert_eq!(gymnasium_id("tic_tac_toe_3d"), "ALE/TicTacToe3D-v5");
        assert_eq!(gymnasium_id("up_n_down"), "ALE/UpNDown-v5");
        assert_eq!(gymnasium_id("pitfall2"), "ALE/Pitfall2-v5");
        // Every listed id resolves back to its game.
        for &game in Game::ALL {
            assert_eq!(Game::from_name(&gymnasium_id(game.name())), Some(game));
        }
    }

    #[test]
    fn listing_has_every_game() {
        let table = listing(false);
        assert_eq!(table.lines().count(), 1 + Game::ALL.len() + 1 + 2);
        let pong = table.lines().find(|l| l.starts_with("pong ")).unwrap();
        assert!(
            pong.contains("ALE/Pong-v5") && pong.contains("paddles"),
            "{pong}"
        );
        assert!(table.contains("warlords"));
        let json = listing(true);
        assert_eq!(json.lines().count(), Game::ALL.len() + 1);
        assert!(json.contains(
            "{\"game\":\"breakout\",\"gymnasium_id\":\"ALE/Breakout-v5\",\"actions\":4,\
             \"controller\":\"paddles\",\"modes\":[0,4,8,12,16,20,24,28,32,36,40,44],\
             \"default_mode\":0,\"difficulties\":[0,1],\"default_difficulty\":0,\"ale\":true}"
        ));
        assert_eq!(list(&(0..16).collect::<Vec<_>>()), "0..15 (16)");
        assert_eq!(list(&[0, 2, 3]), "0, 2, 3");
    }
}
