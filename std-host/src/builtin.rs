//! The game built into `std-host`: Catch, our own Atari 2600 game
//! (`fixtures/roms/catch.asm`). It needs no ROM directory and no ale-py, so `--rom catch`
//! (and a command's default game) always works.

/// The cartridge image, 4K (`fixtures/roms/catch.bin`).
pub const ROM: &[u8] = include_bytes!("../../fixtures/roms/catch.bin");

/// The game's name, as `--rom` takes it and as the core identifies it.
pub const NAME: &str = "catch";

#[cfg(test)]
mod tests {
    use super::*;
    use dqn_core::ale::Game;
    use dqn_core::util::md5::md5;

    #[test]
    fn the_core_knows_the_built_in_game() {
        let id = Game::identify(NAME, &md5(ROM)).unwrap();
        assert_eq!(id.game, Game::Catch);
        assert!(id.md5_matches);
        assert_eq!(Game::Catch.name(), NAME);
    }
}
