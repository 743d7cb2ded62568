//! The volume rows of `eells bench`: direction and rotation fields in a box, [0, 1]³ on n³
//! nodes, through 300 scattered data (`eells_apps::datasets::problems::volume_directions`,
//! `volume_rotations`).

use eells_apps::datasets::problems;

use super::bench::Case;

/// Scattered data of every volume row.
const DATA: usize = 300;

/// The volume cases: 32³, 64³, 128³ → S² and 32³, 64³ → SO(3); with `quick`, 12³ → S² and
/// SO(3) only.
pub(super) fn cases(quick: bool) -> Vec<Case> {
    if quick {
        return vec![
            Case {
                name: "volume_12x12x12_S2",
                series: false,
                build: || problems::volume_directions(12, DATA),
            },
            Case {
                name: "volume_12x12x12_SO3",
                series: false,
                build: || problems::volume_rotations(12, DATA),
            },
        ];
    }
    vec![
        Case {
            name: "volume_32x32x32_S2",
            series: false,
            build: || problems::volume_directions(32, DATA),
        },
        Case {
            name: "volume_64x64x64_S2",
            series: false,
            build: || problems::volume_directions(64, DATA),
        },
        Case {
            name: "volume_128x128x128_S2",
            series: false,
            build: || problems::volume_directions(128, DATA),
        },
        Case {
            name: "volume_32x32x32_SO3",
            series: false,
            build: || problems::volume_rotations(32, DATA),
        },
        Case {
            name: "volume_64x64x64_SO3",
            series: false,
            build: || problems::volume_rotations(64, DATA),
        },
    ]
}
