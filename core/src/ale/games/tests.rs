//! The games' facts against ale-py 0.12.1, and the rules of the paper's seven games on
//! hand-made RAM.

use super::*;

/// ale-py 0.12.1 after `loadROM` of every ROM it ships (`getMinimalActionSet`,
/// `getAvailableModes`, `getAvailableDifficulties`) and `hashlib.md5` of the ROM file.
#[allow(clippy::type_complexity)]
const ALE_PY: [(&str, &str, &[u8], &[u32], &[u32]); 104] = [
    (
        "adventure",
        "4b27f5397c442d25f0c418ccdacf1926",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2],
        &[0, 1, 2, 3],
    ),
    (
        "air_raid",
        "35be55426c1fec32dfb503b4f0651572",
        &[0, 1, 3, 4, 11, 12],
        &[1, 2, 3, 4, 5, 6, 7, 8],
        &[0],
    ),
    (
        "alien",
        "f1a0a23e6464d954e3a9579c4ccd01c8",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3],
        &[0, 1, 2, 3],
    ),
    (
        "amidar",
        "acb7750b4d0c4bd34969802a7deb2990",
        &[0, 1, 2, 3, 4, 5, 10, 11, 12, 13],
        &[0],
        &[0, 3],
    ),
    (
        "assault",
        "de78b3a064d374390ac0710f95edde92",
        &[0, 1, 2, 3, 4, 11, 12],
        &[0],
        &[0],
    ),
    (
        "asterix",
        "89a68746eff7f266bbf08de2483abe55",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0],
        &[0],
    ),
    (
        "asteroids",
        "ccbd36746ed4525821a8083b0d6d2c2c",
        &[0, 1, 2, 3, 4, 5, 6, 7, 10, 11, 12, 13, 14, 15],
        &[
            0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
            24, 25, 26, 27, 28, 29, 30, 31, 128,
        ],
        &[0, 3],
    ),
    (
        "atlantis",
        "9ad36e699ef6f45d9eb6c4cf90475c9f",
        &[0, 1, 11, 12],
        &[0, 1, 2, 3],
        &[0],
    ),
    (
        "atlantis2",
        "826481f6fc53ea47c9f272f7050eedf7",
        &[0, 1, 11, 12],
        &[0],
        &[0],
    ),
    (
        "backgammon",
        "8556b42aa05f94bc29ff39c39b11bff4",
        &[1, 3, 4],
        &[0],
        &[3],
    ),
    (
        "bank_heist",
        "00ce0bdd43aed84a983bef38fe7f5ee3",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 4, 8, 12, 16, 20, 24, 28],
        &[0, 1, 2, 3],
    ),
    (
        "basic_math",
        "819aeeb9a2e11deb54e6de334f843894",
        &[0, 1, 2, 3, 4, 5],
        &[5, 6, 7, 8],
        &[0, 2, 3],
    ),
    (
        "battle_zone",
        "41f252a66c6301f1e8ab3612c19bc5d4",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[1, 2, 3],
        &[0],
    ),
    (
        "beam_rider",
        "79ab4123a83dc11d468fb2108ea09e2e",
        &[0, 1, 2, 3, 4, 6, 7, 11, 12],
        &[0],
        &[0, 1],
    ),
    (
        "berzerk",
        "136f75c4dd02c29283752b7e5799f978",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 17, 18],
        &[0],
    ),
    (
        "blackjack",
        "0a981c03204ac2b278ba392674682560",
        &[0, 1, 2, 5],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "bowling",
        "c9b7afad3bfd922e006a6bfc1d4f3fe7",
        &[0, 1, 2, 5, 10, 13],
        &[0, 2, 4],
        &[0, 1],
    ),
    (
        "boxing",
        "c3ef5c4653212088eda54dc91d787870",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "breakout",
        "f34f08e5eb96e500e851a80be3277a56",
        &[0, 1, 3, 4],
        &[0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44],
        &[0, 1],
    ),
    (
        "carnival",
        "028024fb8e5e5f18ea586652f9799c96",
        &[0, 1, 3, 4, 11, 12],
        &[0],
        &[0],
    ),
    (
        "casino",
        "b816296311019ab69a21cb9e9e235d12",
        &[0, 1, 2, 5],
        &[0, 2, 3],
        &[0, 1, 2, 3],
    ),
    (
        "centipede",
        "91c2098e88a6b13f977af8c003e0bca5",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[22, 86],
        &[0],
    ),
    (
        "chopper_command",
        "c1cb228470a87beb5f36e90ac745da26",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2],
        &[0, 1],
    ),
    (
        "crazy_climber",
        "55ef7b65066428367844342ed59f956c",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1, 2, 3],
        &[0, 1],
    ),
    (
        "crossbow",
        "8cd26dcf249456fe4aeb8db42d49df74",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2, 4, 6],
        &[0, 1],
    ),
    (
        "darkchambers",
        "106855474c69d08c8ffa308d47337269",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "defender",
        "0f643c34e40e3f1daafd9c524d3ffe64",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[1, 2, 3, 4, 5, 6, 7, 8, 9, 16],
        &[0, 1],
    ),
    (
        "demon_attack",
        "f0e0addc07971561ab80d9abe1b8d333",
        &[0, 1, 3, 4, 11, 12],
        &[1, 3, 5, 7],
        &[0, 1],
    ),
    (
        "donkey_kong",
        "36b20c427975760cb9cf4a47e41369e4",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "double_dunk",
        "368d88a6c071caba60b4f778615aae94",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
        &[0],
    ),
    (
        "earthworld",
        "5aea9974b975a6a844e6df10d2b861c4",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "elevator_action",
        "71f8bacfbdca019113f3f0801849057e",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "enduro",
        "94b92a882f6dbaa6993a46e2dcc58402",
        &[0, 1, 3, 4, 5, 8, 9, 11, 12],
        &[0],
        &[0],
    ),
    (
        "entombed",
        "6b683be69f92958abe0e2a9945157ad5",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 2],
    ),
    (
        "et",
        "615a3bf251a38eb6638cdc7ffbde5480",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2],
        &[0, 1, 2, 3],
    ),
    (
        "fishing_derby",
        "b8865f05676e64f3bec72b9defdacfa7",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "flag_capture",
        "30512e0e83903fc05541d2f6a6a62654",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[8, 9, 10],
        &[0],
    ),
    (
        "freeway",
        "8e0ab801b1705a740b476b7f588c6d16",
        &[0, 2, 5],
        &[0, 1, 2, 3, 4, 5, 6, 7],
        &[0, 1],
    ),
    (
        "frogger",
        "081e2c114c9c20b61acf25fc95c71bf4",
        &[0, 2, 3, 4, 5],
        &[0, 1, 2],
        &[0, 1],
    ),
    (
        "frostbite",
        "4ca73eb959299471788f0b685c3ba0b5",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2],
        &[0],
    ),
    (
        "galaxian",
        "211774f4c5739042618be8ff67351177",
        &[0, 1, 3, 4, 11, 12],
        &[1, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1],
    ),
    (
        "gopher",
        "c16c79aad6272baffb8aae9a7fff0864",
        &[0, 1, 2, 3, 4, 10, 11, 12],
        &[0, 2],
        &[0, 1],
    ),
    (
        "gravitar",
        "8ac18076d01a6b63acf6e2cab4968940",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4],
        &[0],
    ),
    (
        "hangman",
        "f16c709df0a6c52f47ff52b9d95b7d8d",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3],
        &[0, 1],
    ),
    (
        "haunted_house",
        "f0a6e99f5875891246c3dbecbf2d2cea",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4, 5, 6, 7, 8],
        &[0, 1],
    ),
    (
        "hero",
        "fca4a5be1251927027f2c24774a02160",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4],
        &[0],
    ),
    (
        "human_cannonball",
        "7972e5101fa548b952d852db24ad6060",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4, 5, 6, 7],
        &[0, 1],
    ),
    (
        "ice_hockey",
        "a4c08c4994eb9d24fb78be1793e82e26",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2],
        &[0, 1, 2, 3],
    ),
    (
        "jamesbond",
        "e51030251e440cffaab1ac63438b44ae",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1],
        &[0],
    ),
    (
        "journey_escape",
        "718ae62c70af4e5fd8e932fee216948a",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1],
    ),
    (
        "kaboom",
        "5428cdfada281c569c74c7308c7f2c26",
        &[0, 1, 3, 4],
        &[0],
        &[0],
    ),
    (
        "kangaroo",
        "4326edb70ff20d0ee5ba58fa5cb09d60",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1],
        &[0],
    ),
    (
        "keystone_kapers",
        "6c1f3f2e359dbf55df462ccbcdd2f6bf",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13],
        &[0],
        &[0],
    ),
    (
        "king_kong",
        "0dd4c69b5f9a7ae96a7a08329496779a",
        &[0, 1, 2, 3, 4, 5],
        &[0, 1, 2, 3],
        &[0],
    ),
    (
        "klax",
        "eed9eaf1a0b6a2b9bc4c8032cb43e3fb",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2],
        &[0],
    ),
    (
        "koolaid",
        "534e23210dd1993c828d944c6ac4d9fb",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0],
        &[0],
    ),
    (
        "krull",
        "4baada22435320d185c95b7dd2bcdb24",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "kung_fu_master",
        "5b92a93b23523ff16e2789b820e2a4c5",
        &[0, 2, 3, 4, 5, 8, 9, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "laser_gates",
        "8e4cd60d93fcde8065c1a2b972a26377",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "lost_luggage",
        "2d76c5d1aad506442b9e9fb67765e051",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1],
        &[0, 1],
    ),
    (
        "mario_bros",
        "e908611d99890733be31733a979c62d8",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2, 4, 6],
        &[0],
    ),
    (
        "miniature_golf",
        "df62a658496ac98a3aa4a6ee5719c251",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1],
    ),
    (
        "montezuma_revenge",
        "3347a6dd59049b15a38394aa2dafa585",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "mr_do",
        "aa7bb54d2c189a31bb1fa20099e42859",
        &[0, 1, 2, 3, 4, 5, 10, 11, 12, 13],
        &[0, 1, 2, 3],
        &[0],
    ),
    (
        "ms_pacman",
        "87e79cd41ce136fd4f72cc6e2c161bee",
        &[0, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1, 2, 3],
        &[0],
    ),
    (
        "name_this_game",
        "36306070f0c90a72461551a7a4f3a209",
        &[0, 1, 3, 4, 11, 12],
        &[8, 24, 40],
        &[0, 1],
    ),
    (
        "othello",
        "113cd09c9771ac278544b7e90efe7df2",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1, 2],
        &[0, 2],
    ),
    (
        "pacman",
        "fc2233fc116faef0d3c31541717ca2db",
        &[0, 2, 3, 4, 5],
        &[0, 1, 2, 3, 4, 5, 6, 7],
        &[0, 1],
    ),
    (
        "phoenix",
        "7e52a95074a66640fcfde124fffd491a",
        &[0, 1, 3, 4, 5, 11, 12, 13],
        &[0],
        &[0],
    ),
    (
        "pitfall",
        "3e90cf23106f2e08b2781e41299de556",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "pitfall2",
        "6d842c96d5a01967be9680080dd5be54",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "pong",
        "60e0ea3cbe0913d39803477945e9e5ec",
        &[0, 1, 3, 4, 11, 12],
        &[0, 1],
        &[0, 1, 2, 3],
    ),
    (
        "pooyan",
        "4799a40b6e889370b7ee55c17ba65141",
        &[0, 1, 2, 5, 10, 13],
        &[10, 30, 50, 70],
        &[0],
    ),
    (
        "private_eye",
        "ef3a4f64b6494ba770862768caf04b86",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3, 4],
        &[0, 1, 2, 3],
    ),
    (
        "qbert",
        "484b0076816a104875e00467d431c2d2",
        &[0, 1, 2, 3, 4, 5],
        &[0],
        &[0, 1],
    ),
    (
        "riverraid",
        "393948436d1f4cc3192410bb918f9724",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1],
    ),
    (
        "road_runner",
        "ce5cc62608be2cd3ed8abd844efb8919",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "robotank",
        "4f618c2429138e0280969193ed6c107e",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "seaquest",
        "240bfbac5163af4df5ae713985386f92",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1],
    ),
    (
        "sir_lancelot",
        "dd0cbe5351551a538414fb9e37fc56e8",
        &[0, 1, 3, 4, 11, 12],
        &[0],
        &[0],
    ),
    (
        "skiing",
        "b76fbadc8ffb1f83e2ca08b6fb4d6c9f",
        &[0, 3, 4],
        &[0],
        &[0],
    ),
    (
        "solaris",
        "e72eb8d4410152bdcb69e7fba327b420",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0],
    ),
    (
        "space_invaders",
        "72ffbef6504b75e69ee1045af9075f66",
        &[0, 1, 3, 4, 11, 12],
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15],
        &[0, 1],
    ),
    (
        "space_war",
        "b702641d698c60bcdc922dbd8c9dd49c",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
    ),
    (
        "star_gunner",
        "a3c1c70024d7aabb41381adbfb6d3b25",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 1, 2, 3],
        &[0],
    ),
    (
        "superman",
        "a9531c763077464307086ec9a1fd057d",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "surround",
        "4d7517ae69f95cfbc053be01312b7dba",
        &[0, 2, 3, 4, 5],
        &[0, 2],
        &[0, 1, 2, 3],
    ),
    (
        "tennis",
        "42cdd6a9e42a3639e190722b8ea3fc51",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 2],
        &[0, 1, 2, 3],
    ),
    (
        "tetris",
        "b0e1ee07fbc73493eac5651a52f90f00",
        &[0, 1, 3, 4, 5],
        &[0],
        &[0],
    ),
    (
        "tic_tac_toe_3d",
        "0db4f4150fecf77e4ce72ca4d04c052f",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1, 2, 3, 4, 5, 6, 7, 8],
        &[0, 2],
    ),
    (
        "time_pilot",
        "fc2104dd2dadf9a6176c1c1c8f87ced9",
        &[0, 1, 2, 3, 4, 5, 10, 11, 12, 13],
        &[0],
        &[0, 1, 2],
    ),
    (
        "trondead",
        "fb27afe896e7c928089307b32e5642ee",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1],
    ),
    (
        "turmoil",
        "7a5463545dfb2dcfdafa6074b2f2c15e",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12],
        &[0, 1, 2, 3, 4, 5, 6, 7, 8],
        &[0],
    ),
    (
        "tutankham",
        "085322bae40d904f53bdcc56df0593fc",
        &[0, 2, 3, 4, 5, 10, 11, 12],
        &[0, 4, 8, 12],
        &[0],
    ),
    (
        "up_n_down",
        "a499d720e7ee35c62424de882a3351b6",
        &[0, 1, 2, 5, 10, 13],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "venture",
        "3e899eba0ca8cd2972da1ae5479b4f0d",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0],
        &[0, 1, 2, 3],
    ),
    (
        "video_checkers",
        "539d26b6e9df0da8e7465f0f5ad863b7",
        &[1, 6, 7, 8, 9],
        &[
            1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14, 15, 16, 17, 18, 19,
        ],
        &[0],
    ),
    (
        "video_chess",
        "f0b7db930ca0e548c41a97160b9f6275",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
        &[0, 1, 2, 3, 4],
        &[0],
    ),
    (
        "video_cube",
        "3f540a30fdee0b20aed7288e4a5ea528",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[
            0, 1, 2, 100, 101, 102, 200, 201, 202, 300, 301, 302, 400, 401, 402, 500, 501, 502,
            600, 601, 602, 700, 701, 702, 800, 801, 802, 900, 901, 902, 1000, 1001, 1002, 1100,
            1101, 1102, 1200, 1201, 1202, 1300, 1301, 1302, 1400, 1401, 1402, 1500, 1501, 1502,
            1600, 1601, 1602, 1700, 1701, 1702, 1800, 1801, 1802, 1900, 1901, 1902, 2000, 2001,
            2002, 2100, 2101, 2102, 2200, 2201, 2202, 2300, 2301, 2302, 2400, 2401, 2402, 2500,
            2501, 2502, 2600, 2601, 2602, 2700, 2701, 2702, 2800, 2801, 2802, 2900, 2901, 2902,
            3000, 3001, 3002, 3100, 3101, 3102, 3200, 3201, 3202, 3300, 3301, 3302, 3400, 3401,
            3402, 3500, 3501, 3502, 3600, 3601, 3602, 3700, 3701, 3702, 3800, 3801, 3802, 3900,
            3901, 3902, 4000, 4001, 4002, 4100, 4101, 4102, 4200, 4201, 4202, 4300, 4301, 4302,
            4400, 4401, 4402, 4500, 4501, 4502, 4600, 4601, 4602, 4700, 4701, 4702, 4800, 4801,
            4802, 4900, 4901, 4902, 5000, 5001, 5002,
        ],
        &[0, 1],
    ),
    (
        "video_pinball",
        "107cc025334211e6d29da0b6be46aec7",
        &[0, 1, 2, 3, 4, 5, 10, 11, 12],
        &[0, 2],
        &[0, 1],
    ),
    (
        "wizard_of_wor",
        "7e8aa18bc9502eb57daaf5e7c1e94da7",
        &[0, 1, 2, 3, 4, 5, 10, 11, 12, 13],
        &[0],
        &[0, 1],
    ),
    (
        "word_zapper",
        "ec3beb6d8b5689e867bafb5d5f507491",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[
            0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
        ],
        &[0, 1, 2, 3],
    ),
    (
        "yars_revenge",
        "c5930d0e8cdae3e037349bfa08e871be",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 32, 64, 96],
        &[0, 1],
    ),
    (
        "zaxxon",
        "eea0da9b987d661264cce69a7c13c3bd",
        &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17],
        &[0, 8, 16, 24],
        &[0],
    ),
];

fn ids(actions: &[Action]) -> Vec<u8> {
    actions.iter().map(|a| a.id()).collect()
}

#[test]
fn every_game_ale_py_ships_is_here_with_its_facts() {
    assert_eq!(Game::ALL.len(), ALE_PY.len());
    for (name, md5, minimal, modes, difficulties) in ALE_PY {
        let game = Game::from_name(name).unwrap_or_else(|| panic!("{name} missing"));
        let spec = game.spec();
        assert_eq!(spec.md5_hex, md5, "{name}");
        assert_eq!(ids(spec.minimal_actions), minimal, "{name}");
        assert_eq!(spec.modes, modes, "{name}");
        assert_eq!(spec.difficulties, difficulties, "{name}");
        assert_eq!(spec.default_mode(), modes[0], "{name}");
        assert!(!MULTI_AGENT_ONLY.contains(&name));
    }
}

#[test]
fn table_order_is_alphabetical_like_ales() {
    // ALE's Roms.cpp lists the games alphabetically by class name, which is the ROM
    // names' order here; identification walks it.
    let names: Vec<&str> = Game::ALL.iter().map(|g| g.name()).collect();
    let mut sorted = names.clone();
    sorted.sort_by_key(|n| n.replace('_', ""));
    assert_eq!(names.len(), 104);
    assert_eq!(names[0], "adventure");
    assert_eq!(names[103], "zaxxon");
}

#[test]
fn names_and_gymnasium_ids_resolve() {
    let cases = [
        ("montezuma_revenge", Some(Game::MontezumaRevenge)),
        ("MONTEZUMA_REVENGE", Some(Game::MontezumaRevenge)),
        ("ALE/MontezumaRevenge-v5", Some(Game::MontezumaRevenge)),
        ("PongNoFrameskip-v4", Some(Game::Pong)),
        ("SpaceInvaders-v4", Some(Game::SpaceInvaders)),
        ("ALE/SpaceInvaders-ram-v5", Some(Game::SpaceInvaders)),
        ("BreakoutDeterministic-v4", Some(Game::Breakout)),
        ("ALE/TicTacToe3D-v5", Some(Game::TicTacToe3d)),
        ("ALE/Pitfall2-v5", Some(Game::Pitfall2)),
        ("ale/pong-v5", Some(Game::Pong)),
        ("Pong-v", None),
        ("catch", Some(Game::Catch)),
        ("q*bert", None),
        ("ALE/Combat-v5", None),
        ("", None),
        ("-v5", None),
    ];
    for (name, want) in cases {
        assert_eq!(Game::from_name(name), want, "{name}");
    }
}

#[test]
fn identification_follows_build_rom_rl_wrapper() {
    let pong = Game::Pong.spec().md5();
    let unknown = [0u8; 16];
    assert_eq!(
        Game::identify("whatever", &pong),
        Some(Identified {
            game: Game::Pong,
            md5_matches: true
        })
    );
    assert_eq!(
        Game::identify("Space_Invaders", &unknown),
        Some(Identified {
            game: Game::SpaceInvaders,
            md5_matches: false
        })
    );
    // Table order decides: Breakout's MD5 under Pong's name is Breakout.
    let breakout = Game::Breakout.spec().md5();
    assert_eq!(
        Game::identify("pong", &breakout).map(|i| i.game),
        Some(Game::Breakout)
    );
    assert_eq!(
        Game::identify("tetris", &unknown).map(|i| i.game),
        Some(Game::Tetris)
    );
    assert_eq!(Game::identify("combat", &unknown), None);
}

#[test]
fn controllers_and_display_properties() {
    for &game in Game::ALL {
        let spec = game.spec();
        let paddles = matches!(
            game,
            Game::Backgammon
                | Game::Blackjack
                | Game::Breakout
                | Game::Casino
                | Game::Kaboom
                | Game::Pong
        );
        assert_eq!(spec.uses_paddles(), paddles, "{game}");
    }
    assert_eq!(Game::Qbert.spec().y_start, 40);
    assert_eq!(
        (Game::Carnival.spec().y_start, Game::Carnival.spec().height),
        (26, 214)
    );
    assert_eq!(Game::JourneyEscape.spec().height, 230);
    assert_eq!(
        (Game::Pooyan.spec().y_start, Game::Pooyan.spec().height),
        (26, 220)
    );
    assert!(Game::Pong.spec().swap_paddles);
    assert!(Game::Surround.spec().swap_ports && Game::WizardOfWor.spec().swap_ports);
    assert!(!Game::MsPacman.spec().hmove_blanks);
    assert_eq!(Game::Backgammon.spec().paddle_max, 1_000_000);
    assert_eq!(Game::Blackjack.spec().paddle_max, 795_000);
}

fn ram_with(writes: &[(u8, u8)]) -> Ram {
    let mut ram = [0u8; RAM_SIZE];
    for &(addr, v) in writes {
        ram[usize::from(addr & 0x7F)] = v;
    }
    ram
}

#[test]
fn memory_helpers() {
    let ram = ram_with(&[(0xBA, 0x56), (0xB9, 0x34), (0xB8, 0x12), (0x80, 0xFA)]);
    let m = Memory::new(&ram, None);
    assert_eq!(m.bcd(0xBA), 56);
    assert_eq!(m.bcd(0x3A), 56);
    assert_eq!(m.bcd2(0xBA, 0xB9), 3456);
    assert_eq!(m.bcd3(0xBA, 0xB9, 0xB8), 123_456);
    // Non-decimal nibbles count as 10..15, as in ALE.
    assert_eq!(m.bcd(0x80), 160);
    let digits = ram_with(&[(0x9C, 0x0A), (0x9D, 0xF3), (0x9E, 0x01)]);
    assert_eq!(Memory::new(&digits, None).blank_digits(0x9C, 3, 1), 130);
    let mut cart = [0u8; 128];
    cart[0x34] = 0x42;
    let m = Memory::new(&ram, Some(&cart));
    assert_eq!(
        (
            m.cart(0xF0B4),
            m.cart(0xF034),
            Memory::new(&ram, None).cart(0xF0B4)
        ),
        (0x42, 0, 0)
    );
}

/// Steps `game`'s rules over RAM images, returning (reward, terminal, lives) after each.
fn run(game: Game, frames: &[&[(u8, u8)]]) -> Vec<(i32, bool, i32)> {
    let mut rules = game.rules();
    frames
        .iter()
        .map(|w| {
            rules.step_ram(&ram_with(w));
            (rules.reward(), rules.is_terminal(), rules.lives())
        })
        .collect()
}

#[test]
fn breakout_ends_only_after_the_start() {
    assert_eq!(
        run(
            Game::Breakout,
            &[&[], &[(0xB9, 5), (0xCD, 0x27), (0xCC, 0xF3)], &[(0xB9, 0)]]
        ),
        [(0, false, 0), (327, false, 5), (-327, true, 0)]
    );
}

#[test]
fn pong_points_and_end() {
    assert_eq!(
        run(
            Game::Pong,
            &[
                &[(0x8D, 1)],
                &[(0x8D, 1), (0x8E, 1)],
                &[(0x8D, 21), (0x8E, 1)]
            ]
        ),
        [(-1, false, 0), (1, false, 0), (-20, true, 0)]
    );
}

#[test]
fn qbert_lives_and_end() {
    let got = run(
        Game::Qbert,
        &[
            &[(0x88, 2), (0xDB, 0x25)],
            &[(0x88, 1), (0xDB, 0x25)],
            &[(0xDB, 0x25)],
            &[(0x88, 0xFF), (0xDB, 0x25)],
            &[(0x88, 0xFE)],
        ],
    );
    assert_eq!(
        got,
        [
            (25, false, 4),
            (0, false, 3),
            (0, false, 2),
            (0, false, 1),
            (0, true, 0)
        ]
    );
    // Death and restart in one frame ends the game.
    assert!(run(Game::Qbert, &[&[(0x88, 0xFF)], &[(0x88, 2)]])[1].1);
}

#[test]
fn beam_rider_counts_a_lost_life_only_when_flagged() {
    let got = run(
        Game::BeamRider,
        &[
            &[(0x85, 2)],
            &[(0x85, 1)],
            &[(0x85, 1), (0x8C, 1)],
            &[(0x85, 0xFF), (0x8C, 1)],
        ],
    );
    assert_eq!(got.iter().map(|g| g.2).collect::<Vec<_>>(), [3, 3, 2, 0]);
    assert!(got[3].1);
}

#[test]
fn enduro_counts_cars_over_days() {
    let got = run(
        Game::Enduro,
        &[
            &[(0xAD, 1), (0xAB, 0x00), (0xAC, 0x02)],
            &[(0xAD, 1), (0xAB, 0x90), (0xAC, 0x01)],
            &[(0xAD, 2), (0xAB, 0x00), (0xAC, 0x03)],
            &[(0xAF, 0xFF)],
        ],
    );
    assert_eq!(
        got,
        [
            (0, false, 0),
            (10, false, 0),
            (190, false, 0),
            (-200, true, 0)
        ]
    );
}

#[test]
fn seaquest_score_lives_and_end() {
    let got = run(
        Game::Seaquest,
        &[
            &[(0xBA, 0x20), (0xBB, 3)],
            &[(0xBA, 0x40), (0xB9, 0x01), (0xBB, 2)],
            &[(0xA3, 1)],
        ],
    );
    assert_eq!(got, [(20, false, 4), (120, false, 3), (-140, true, 0)]);
}

#[test]
fn space_invaders_score_wraps() {
    let got = run(
        Game::SpaceInvaders,
        &[
            &[(0xE8, 0x90), (0xE6, 0x99), (0xC9, 3)],
            &[(0xE8, 0x10), (0xC9, 3)],
            &[(0xC9, 0)],
        ],
    );
    assert_eq!(got, [(9990, false, 3), (20, false, 3), (9990, true, 0)]);
}

#[test]
fn rules_reset_to_the_initial_state() {
    for game in Game::every() {
        let mut rules = game.rules();
        rules.step_ram(&[0x5A; RAM_SIZE]);
        rules.reset();
        assert_eq!(rules, game.rules(), "{game}");
    }
}
