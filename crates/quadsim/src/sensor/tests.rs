use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use approx::assert_relative_eq;
use nalgebra::{Point3, Vector3};
use proptest::prelude::*;

use super::*;

/// The ground plane z = 0, seen from above.
struct Ground;

impl RayWorld for Ground {
    fn first_hit(&self, o: &Point3<f64>, d: &Vector3<f64>, max_m: f64, _t_s: f64) -> Option<f64> {
        let t = -o.z / d.z;
        (d.z < 0.0 && t <= max_m).then_some(t)
    }
}

/// A wall `x = at_x_m` that moves at `speed_mps` along +x.
struct MovingWall {
    at_x_m: f64,
    speed_mps: f64,
}

impl RayWorld for MovingWall {
    fn first_hit(&self, o: &Point3<f64>, d: &Vector3<f64>, max_m: f64, t_s: f64) -> Option<f64> {
        let t = (self.at_x_m + self.speed_mps * t_s - o.x) / d.x;
        (d.x > 0.0 && (0.0..=max_m).contains(&t)).then_some(t)
    }
}

/// A world whose cost per ray varies a lot, so threads finish their tasks out of order.
struct Uneven;

impl RayWorld for Uneven {
    fn first_hit(&self, o: &Point3<f64>, d: &Vector3<f64>, max_m: f64, _t_s: f64) -> Option<f64> {
        let spins = ((d.x * 1e3).abs() as u64) % 2000;
        let mut acc = 0.0f64;
        for i in 0..spins {
            acc += (i as f64 * d.y).sin();
        }
        let r = (o.z + 3.0 + d.z * 2.0 + acc * 1e-12).abs();
        (r <= max_m && d.y > -0.5).then_some(r)
    }
}

fn invalid_name(e: &SimError) -> &'static str {
    match e {
        SimError::InvalidInput { name, .. } => name,
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn lidar_ranges_to_the_ground_are_the_analytic_slant_ranges() {
    let lidar = Lidar::new(LidarConfig::default()).expect("defaults are valid");
    let height_m = 1.0;
    let scan = lidar
        .scan(
            &Ground,
            &SensorPose::new(Point3::new(3.0, -1.0, height_m)),
            0.0,
        )
        .expect("finite pose");
    let samples = lidar.config().horizontal_samples as usize;
    let mut points = scan.points.iter();
    for channel in 0..lidar.config().channels {
        let el = lidar.elevation_rad(channel);
        for s in 0..samples {
            let ray = channel as usize * samples + s;
            if el < 0.0 {
                assert!(scan.hit[ray]);
                assert_relative_eq!(scan.ranges_m[ray], height_m / (-el).sin(), epsilon = 1e-9);
                let p = points.next().expect("one point per return");
                assert_relative_eq!(p.z, 0.0, epsilon = 1e-9);
            } else {
                assert!(!scan.hit[ray], "beam {channel} at {el} rad points up");
                assert_eq!(scan.ranges_m[ray].to_bits(), 100.0f64.to_bits());
            }
        }
    }
    assert!(points.next().is_none(), "no point without a return");
}

#[test]
fn lidar_beams_span_the_vertical_field_of_view() {
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    assert_relative_eq!(lidar.elevation_rad(0), -15f64.to_radians(), epsilon = 1e-15);
    assert_relative_eq!(lidar.elevation_rad(15), 15f64.to_radians(), epsilon = 1e-15);
    assert_eq!(lidar.ray_count(), 16 * 1024);
    assert_relative_eq!(lidar.period_s(), 0.1);
    for d in lidar.directions() {
        assert_relative_eq!(d.norm(), 1.0, epsilon = 1e-15);
    }
    let one = Lidar::new(LidarConfig {
        channels: 1,
        vertical_fov_rad: [-0.2, 0.1],
        ..LidarConfig::default()
    })
    .expect("valid");
    assert_relative_eq!(one.elevation_rad(0), -0.05);
}

#[test]
fn yaw_turns_the_forward_ray_left_and_pitch_raises_it() {
    let forward = Vector3::x();
    let yawed = SensorPose::new(Point3::origin()).with_yaw(FRAC_PI_2);
    assert_relative_eq!(
        yawed.world_from_sensor() * forward,
        Vector3::y(),
        epsilon = 1e-15
    );
    let pitched = SensorPose::new(Point3::origin()).with_pitch(FRAC_PI_4);
    let up = pitched.world_from_sensor() * forward;
    assert_relative_eq!(up, Vector3::new(1.0, 0.0, 1.0).normalize(), epsilon = 1e-15);
    // Pitch first, then yaw: the raised ray keeps its elevation when the heading turns.
    let both = pitched.with_yaw(FRAC_PI_2).world_from_sensor() * forward;
    assert_relative_eq!(
        both,
        Vector3::new(0.0, 1.0, 1.0).normalize(),
        epsilon = 1e-15
    );
}

#[test]
fn a_pitched_lidar_sees_a_wall_at_the_rotated_ranges() {
    let lidar = Lidar::new(LidarConfig {
        channels: 5,
        horizontal_samples: 4,
        ..LidarConfig::default()
    })
    .expect("valid");
    let wall = MovingWall {
        at_x_m: 10.0,
        speed_mps: 0.0,
    };
    let pitch = 0.1;
    let pose = SensorPose::new(Point3::new(0.0, 0.0, 5.0)).with_pitch(pitch);
    let scan = lidar.scan(&wall, &pose, 0.0).expect("finite");
    for channel in 0..5 {
        // Azimuth 0: the beam's angle above the horizon is its elevation plus the pitch.
        let ray = channel as usize * 4;
        let angle = lidar.elevation_rad(channel) + pitch;
        assert_relative_eq!(scan.ranges_m[ray], 10.0 / angle.cos(), epsilon = 1e-9);
    }
}

#[test]
fn moving_worlds_are_seen_at_the_scan_time() {
    let lidar = Lidar::new(LidarConfig {
        channels: 1,
        horizontal_samples: 1,
        vertical_fov_rad: [0.0, 0.0],
        ..LidarConfig::default()
    })
    .expect("valid");
    let wall = MovingWall {
        at_x_m: 10.0,
        speed_mps: 2.0,
    };
    let pose = SensorPose::new(Point3::origin());
    for t_s in [0.0, 1.5, 4.0] {
        let scan = lidar.scan(&wall, &pose, t_s).expect("finite");
        assert_relative_eq!(scan.ranges_m[0], 10.0 + 2.0 * t_s, epsilon = 1e-12);
        assert_relative_eq!(scan.points[0], Point3::new(10.0 + 2.0 * t_s, 0.0, 0.0));
        assert_relative_eq!(scan.t_s, t_s);
    }
}

#[test]
fn depth_camera_rays_go_through_pixel_centres() {
    let camera = DepthCamera::new(DepthCameraConfig::default()).expect("defaults are valid");
    assert_eq!(camera.ray_count(), 320 * 240);
    assert_relative_eq!(camera.focal_length_px(), 160.0, epsilon = 1e-12);
    assert_relative_eq!(camera.vertical_fov_rad(), 2.0 * (120.0f64 / 160.0).atan());
    let d = camera.directions();
    // The top-left pixel looks left and up, the bottom-right one right and down.
    let top_left = Vector3::new(160.0, 159.5, 119.5).normalize();
    assert_relative_eq!(d[0], top_left, epsilon = 1e-15);
    let bottom_right = Vector3::new(160.0, -159.5, -119.5).normalize();
    assert_relative_eq!(d[320 * 240 - 1], bottom_right, epsilon = 1e-15);
}

#[test]
fn depth_camera_ranges_are_ray_lengths_and_z_depths_are_flat_on_a_facing_wall() {
    let camera = DepthCamera::new(DepthCameraConfig {
        width_px: 16,
        height_px: 12,
        ..DepthCameraConfig::default()
    })
    .expect("valid");
    let wall = MovingWall {
        at_x_m: 7.0,
        speed_mps: 0.0,
    };
    let scan = camera
        .scan(&wall, &SensorPose::new(Point3::new(1.0, 0.0, 0.0)), 0.0)
        .expect("finite");
    assert!(scan.hit.iter().all(|&h| h));
    for (range, d) in scan.ranges_m.iter().zip(camera.directions()) {
        assert_relative_eq!(*range, 6.0 / d.x, epsilon = 1e-12);
    }
    for z in camera.z_depths_m(&scan).expect("same camera") {
        assert_relative_eq!(z, 6.0, epsilon = 1e-12);
    }
    let lidar_scan = Lidar::new(LidarConfig::default())
        .expect("valid")
        .scan(&wall, &SensorPose::new(Point3::origin()), 0.0)
        .expect("finite");
    assert!(matches!(
        camera.z_depths_m(&lidar_scan),
        Err(SimError::LengthMismatch { expected: 192, .. })
    ));
}

#[test]
fn rays_without_a_return_carry_the_range_limit_and_no_point() {
    let camera = DepthCamera::new(DepthCameraConfig {
        width_px: 8,
        height_px: 6,
        range_m: 5.0,
        ..DepthCameraConfig::default()
    })
    .expect("valid");
    // The wall is 6 m away along the axis: beyond the camera's 5 m.
    let wall = MovingWall {
        at_x_m: 6.0,
        speed_mps: 0.0,
    };
    let scan = camera
        .scan(&wall, &SensorPose::new(Point3::origin()), 0.0)
        .expect("finite");
    assert!(scan.hit.iter().all(|&h| !h));
    assert!(scan.points.is_empty());
    assert!(
        scan.ranges_m
            .iter()
            .all(|&r| r.to_bits() == 5.0f64.to_bits())
    );
}

/// A default lidar but for its noise and a 2 km range, so every beam below the horizon sees the
/// ground from 20 m up.
fn noisy(seed: u64, std_m: f64) -> Lidar {
    Lidar::new(LidarConfig {
        range_m: 2000.0,
        noise_std_m: std_m,
        seed,
        ..LidarConfig::default()
    })
    .expect("valid")
}

#[test]
fn range_noise_is_reproducible_and_keyed_by_seed_and_time() {
    let pose = SensorPose::new(Point3::new(0.0, 0.0, 20.0));
    let a = noisy(7, 0.05).scan(&Ground, &pose, 1.0).expect("finite");
    let again = noisy(7, 0.05).scan(&Ground, &pose, 1.0).expect("finite");
    assert_eq!(a, again, "same seed, same time: same bits");
    let other_seed = noisy(8, 0.05).scan(&Ground, &pose, 1.0).expect("finite");
    let other_time = noisy(7, 0.05).scan(&Ground, &pose, 1.1).expect("finite");
    let exact = noisy(7, 0.0).scan(&Ground, &pose, 1.0).expect("finite");
    for other in [&other_seed, &other_time, &exact] {
        let same = a
            .ranges_m
            .iter()
            .zip(&other.ranges_m)
            .zip(&a.hit)
            .filter(|((x, y), h)| **h && x.to_bits() == y.to_bits())
            .count();
        assert_eq!(same, 0, "every return differs");
    }
    // The flags and the rays without a return are untouched by noise.
    assert_eq!(a.hit, exact.hit);
}

#[test]
fn range_noise_has_the_configured_mean_and_deviation() {
    let std_m = 0.03;
    let pose = SensorPose::new(Point3::new(0.0, 0.0, 20.0));
    let exact = noisy(3, 0.0).scan(&Ground, &pose, 0.0).expect("finite");
    let scan = noisy(3, std_m).scan(&Ground, &pose, 0.0).expect("finite");
    let errors: Vec<f64> = scan
        .ranges_m
        .iter()
        .zip(&exact.ranges_m)
        .zip(&scan.hit)
        .filter(|(_, h)| **h)
        .map(|((r, e), _)| r - e)
        .collect();
    let n = errors.len() as f64;
    assert_eq!(errors.len(), 8 * 1024);
    let mean = errors.iter().sum::<f64>() / n;
    let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0);
    // Five standard errors: the mean's is σ/√n, the deviation's about σ/√(2n).
    assert!(mean.abs() < 5.0 * std_m / n.sqrt(), "mean {mean}");
    assert!(
        (var.sqrt() - std_m).abs() < 5.0 * std_m / (2.0 * n).sqrt(),
        "std {}",
        var.sqrt()
    );
    // Within 3σ: about 0.27 % outside, as a normal distribution has.
    let outside = errors.iter().filter(|e| e.abs() > 3.0 * std_m).count() as f64 / n;
    assert!((0.0005..0.006).contains(&outside), "{outside}");
}

#[test]
fn noisy_ranges_stay_within_zero_and_the_range_limit() {
    let lidar = Lidar::new(LidarConfig {
        range_m: 3.0,
        noise_std_m: 2.0,
        ..LidarConfig::default()
    })
    .expect("valid");
    let scan = lidar
        .scan(&Ground, &SensorPose::new(Point3::new(0.0, 0.0, 0.5)), 0.0)
        .expect("finite");
    assert!(scan.ranges_m.iter().all(|r| (0.0..=3.0).contains(r)));
    assert!(scan.ranges_m.contains(&0.0) && scan.hit.iter().any(|&h| h));
}

fn scan_on_threads(threads: usize) -> (Scan, Scan) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let lidar = noisy(11, 0.02);
    let camera = DepthCamera::new(DepthCameraConfig {
        noise_std_m: 0.01,
        seed: 5,
        ..DepthCameraConfig::default()
    })
    .expect("valid");
    let pose = SensorPose::new(Point3::new(0.3, 0.1, 1.0))
        .with_yaw(0.4)
        .with_pitch(-0.2);
    pool.install(|| {
        (
            lidar.scan(&Uneven, &pose, 2.0).expect("finite"),
            camera.scan(&Uneven, &pose, 2.0).expect("finite"),
        )
    })
}

#[test]
fn scans_are_the_same_bits_on_one_and_two_threads() {
    let (lidar_1, camera_1) = scan_on_threads(1);
    let (lidar_2, camera_2) = scan_on_threads(2);
    assert!(lidar_1.hit.iter().any(|&h| h) && lidar_1.hit.iter().any(|&h| !h));
    assert_eq!(lidar_1, lidar_2);
    assert_eq!(camera_1, camera_2);
}

#[test]
fn lidar_settings_out_of_range_are_refused_by_name() {
    let cases: [(LidarConfig, &str, &str); 9] = [
        (
            LidarConfig {
                channels: 0,
                ..LidarConfig::default()
            },
            "lidar channels",
            "got 0",
        ),
        (
            LidarConfig {
                horizontal_samples: 0,
                ..LidarConfig::default()
            },
            "lidar horizontal_samples",
            "got 0",
        ),
        (
            LidarConfig {
                channels: 1 << 16,
                horizontal_samples: 1 << 16,
                ..LidarConfig::default()
            },
            "lidar channels × horizontal_samples",
            "4294967296",
        ),
        (
            LidarConfig {
                range_m: f64::NAN,
                ..LidarConfig::default()
            },
            "lidar range_m",
            "NaN",
        ),
        (
            LidarConfig {
                range_m: 0.0,
                ..LidarConfig::default()
            },
            "lidar range_m",
            "got 0",
        ),
        (
            LidarConfig {
                vertical_fov_rad: [-0.1, 2.0],
                ..LidarConfig::default()
            },
            "lidar vertical_fov_rad",
            "2",
        ),
        (
            LidarConfig {
                vertical_fov_rad: [0.2, 0.1],
                ..LidarConfig::default()
            },
            "lidar vertical_fov_rad",
            "[0.2, 0.1]",
        ),
        (
            LidarConfig {
                noise_std_m: -1.0,
                ..LidarConfig::default()
            },
            "lidar noise_std_m",
            "-1",
        ),
        (
            LidarConfig {
                rate_hz: f64::INFINITY,
                ..LidarConfig::default()
            },
            "lidar rate_hz",
            "inf",
        ),
    ];
    for (config, name, value) in cases {
        let e = Lidar::new(config).expect_err("out of range");
        assert_eq!(invalid_name(&e), name);
        assert!(e.to_string().contains(value), "{e}");
    }
}

#[test]
fn depth_camera_settings_out_of_range_are_refused_by_name() {
    let cases: [(DepthCameraConfig, &str, &str); 6] = [
        (
            DepthCameraConfig {
                width_px: 0,
                ..DepthCameraConfig::default()
            },
            "depth camera width_px",
            "got 0",
        ),
        (
            DepthCameraConfig {
                height_px: 0,
                ..DepthCameraConfig::default()
            },
            "depth camera height_px",
            "got 0",
        ),
        (
            DepthCameraConfig {
                width_px: 5000,
                height_px: 5000,
                ..DepthCameraConfig::default()
            },
            "depth camera width_px × height_px",
            "25000000",
        ),
        (
            DepthCameraConfig {
                horizontal_fov_rad: std::f64::consts::PI,
                ..DepthCameraConfig::default()
            },
            "depth camera horizontal_fov_rad",
            "3.14",
        ),
        (
            DepthCameraConfig {
                horizontal_fov_rad: f64::NAN,
                ..DepthCameraConfig::default()
            },
            "depth camera horizontal_fov_rad",
            "NaN",
        ),
        (
            DepthCameraConfig {
                range_m: -2.0,
                ..DepthCameraConfig::default()
            },
            "depth camera range_m",
            "-2",
        ),
    ];
    for (config, name, value) in cases {
        let e = DepthCamera::new(config).expect_err("out of range");
        assert_eq!(invalid_name(&e), name);
        assert!(e.to_string().contains(value), "{e}");
    }
}

#[test]
fn non_finite_poses_and_times_are_refused_by_name() {
    let lidar = Lidar::new(LidarConfig::default()).expect("valid");
    let origin = SensorPose::new(Point3::origin());
    let cases = [
        (
            SensorPose::new(Point3::new(f64::NAN, 0.0, 0.0)),
            0.0,
            "sensor position x",
        ),
        (origin.with_yaw(f64::INFINITY), 0.0, "sensor yaw_rad"),
        (origin.with_pitch(f64::NAN), 0.0, "sensor pitch_rad"),
        (origin, f64::NAN, "scan time t_s"),
    ];
    for (pose, t_s, name) in cases {
        let e = lidar.scan(&Ground, &pose, t_s).expect_err("not finite");
        assert_eq!(invalid_name(&e), name);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Whatever the pose, a level ray's return on a facing wall is where the wall is.
    #[test]
    fn points_lie_on_their_rays_at_their_ranges(
        x in -5.0..5.0f64, z in 0.5..30.0f64, yaw in -3.0..3.0f64, pitch in -1.2..1.2f64,
    ) {
        let lidar = Lidar::new(LidarConfig { horizontal_samples: 64, ..LidarConfig::default() })
            .expect("valid");
        let pose = SensorPose::new(Point3::new(x, 1.0, z)).with_yaw(yaw).with_pitch(pitch);
        let scan = lidar.scan(&Ground, &pose, 0.0).expect("finite");
        let rotation = pose.world_from_sensor();
        let mut points = scan.points.iter();
        for (ray, d) in lidar.directions().iter().enumerate() {
            if scan.hit[ray] {
                let p = points.next().expect("a point per return");
                let expected = pose.position + rotation * d * scan.ranges_m[ray];
                prop_assert!((p - expected).norm() < 1e-9);
                prop_assert!(p.z.abs() < 1e-9);
            } else {
                prop_assert_eq!(scan.ranges_m[ray].to_bits(), 100.0f64.to_bits());
            }
        }
        prop_assert!(points.next().is_none());
    }
}
