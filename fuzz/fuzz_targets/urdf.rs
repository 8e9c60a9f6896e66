//! The URDF front end on arbitrary bytes: `parse_urdf` returns a robot or a clean error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(robot) = pdac_codegen::parse_urdf(&text) {
        // What is accepted is a tree of finite numbers.
        for body in &robot.bodies {
            for part in &body.parts {
                let i = &part.inertial;
                assert!(i.mass.is_finite() && i.mass >= 0.0);
                assert!(i.inertia.iter().all(|v| v.is_finite()));
            }
            if let Some(joint) = &body.joint {
                assert!(joint.axis.iter().all(|v| v.is_finite()));
            }
        }
    }
});
