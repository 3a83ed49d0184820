use super::caption::*;
use super::movie::*;
use super::palette::*;
use super::schedule::schedule;
use super::*;
use crate::brain::Classic;
use crate::draw::canvas::rgb;
use crate::plot::png::tests::classic_color;
use crate::plot::scene::{RAY_HIT, RAY_MISS};
use crate::plot::style::{INK, OBSTACLE_FILL, WHITE};
use crate::supervisor::State;

#[test]
fn every_robot_moves_in_the_animation() {
    use image::AnimationDecoder;
    let (map, robot, result) = crate::plot::png::tests::two_robots();
    let options = GifOptions {
        max_frames: 30,
        ..GifOptions::default()
    };
    let movie = Movie::new(&map, std::slice::from_ref(&robot), &result, &options, &[]).unwrap();
    let gif = render_run_gif(&map, &robot, &result, &options).unwrap();
    let frames: Vec<image::RgbaImage> =
        image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&gif))
            .unwrap()
            .into_frames()
            .map(|f| f.unwrap().into_buffer())
            .collect();
    let body_px = (movie.body.radius_m * movie.proj.ppm()) as f32;
    let tint = state_tint(classic_color(State::GoToGoal));
    for start in movie.starts.iter().flatten() {
        let at = movie.proj.px([start.x, start.y]);
        // In the first frame each robot sits on its start, filled with
        // the tint of its state; in the last it has left.
        let fill = |img: &image::RgbaImage| {
            crate::plot::png::tests::count_near(img, at, body_px, |p| {
                p == [tint[0], tint[1], tint[2]]
            })
        };
        assert!(fill(&frames[0]) > 50, "{start:?}: {}", fill(&frames[0]));
        // (The path's anti-aliased edges share the tint.)
        let (first, last) = (fill(&frames[0]), fill(frames.last().unwrap()));
        assert!(last * 3 < first, "{start:?}: {first} then {last}");
    }
}

#[test]
fn a_crowd_is_counted_in_the_caption() {
    use crate::geometry::Pose;
    use crate::sim::{RobotSpec, RunOptions, Simulation};
    let map = Map::load("maps/a.toml").unwrap();
    let robot = RobotDescription::khepera_iii();
    let specs: Vec<RobotSpec> = (0..6)
        .map(|i| RobotSpec {
            description: robot.clone(),
            start: Pose::new(-0.5, 0.3 * i as f64 - 0.75, 0.0),
            goal: [1.6, 0.3 * i as f64 - 0.75],
            brain: crate::brain::BrainConfig::classic(),
        })
        .collect();
    let options = RunOptions {
        max_time_s: 3.0,
        ..RunOptions::default()
    };
    let result = Simulation::with_robots(&map, &specs, options)
        .unwrap()
        .run(true);
    let gif = GifOptions {
        max_frames: 8,
        max_side_px: 300,
        ..GifOptions::default()
    };
    let bytes = render_run_gif(&map, &robot, &result, &gif).unwrap();
    assert_eq!(&bytes[..6], b"GIF89a");
    let movie = Movie::new(&map, std::slice::from_ref(&robot), &result, &gif, &[]).unwrap();
    assert!(movie.width.max(movie.height) <= 300);
    assert_eq!(
        caption_lines(6, movie.width, caption_item_px(&movie.states)),
        2
    );
}

#[test]
fn real_time_at_20_hz_is_every_second_step_at_10_cs() {
    let s = schedule(195, 0.05, &GifOptions::default());
    assert_eq!(s.steps.len(), 99);
    assert_eq!(&s.steps[..3], &[0, 2, 4]);
    assert_eq!(*s.steps.last().unwrap(), 195);
    assert!(s.delays_cs[..97].iter().all(|&d| d == 10));
    assert_eq!(s.delays_cs[97], 5);
    let total: u32 = s.delays_cs.iter().sum();
    assert_eq!(total, 975 + 10);
}

#[test]
fn speed_and_frame_caps_keep_the_playback_time() {
    let fast = GifOptions {
        speed: 2.0,
        ..GifOptions::default()
    };
    let s = schedule(1200, 0.05, &fast);
    assert_eq!(s.steps[1], 4);
    assert!(s.delays_cs.iter().all(|&d| d == 10));
    assert_eq!(s.delays_cs.iter().sum::<u32>(), 3000 + 10);
    // 10 minutes at 20 Hz: 12,000 steps, far more than 600 frames at 10 fps.
    let s = schedule(12_000, 0.05, &GifOptions::default());
    assert!(s.steps.len() <= 600, "{}", s.steps.len());
    let total: u32 = s.delays_cs.iter().sum();
    let stride = s.steps[1] - s.steps[0];
    assert!((total as f64 - 60_000.0).abs() <= stride as f64 * 5.0 + 1.0);
    // An odd period: rounding is spread so the total stays right.
    let odd = GifOptions {
        speed: 0.7,
        ..GifOptions::default()
    };
    let s = schedule(1000, 0.033, &odd);
    let total: u32 = s.delays_cs.iter().sum();
    let stride = (s.steps[1] - s.steps[0]) as f64;
    let expect = 1000.0 * 0.033 / 0.7 * 100.0;
    assert!((total as f64 - expect).abs() <= stride * 0.033 / 0.7 * 100.0 + 1.0);
    assert!(s.delays_cs.iter().all(|&d| d >= 2));
    // A run of no steps is one frame.
    let s = schedule(0, 0.05, &GifOptions::default());
    assert_eq!(s.steps, vec![0]);
}

#[test]
fn bad_options_are_refused() {
    for o in [
        GifOptions {
            speed: 0.0,
            ..GifOptions::default()
        },
        GifOptions {
            speed: f64::NAN,
            ..GifOptions::default()
        },
        GifOptions {
            fps: 100.0,
            ..GifOptions::default()
        },
        GifOptions {
            max_side_px: 10,
            ..GifOptions::default()
        },
        GifOptions {
            max_frames: 1,
            ..GifOptions::default()
        },
    ] {
        assert!(matches!(o.check(), Err(PlotError::Options(_))), "{o:?}");
    }
    assert!(GifOptions::default().check().is_ok());
}

#[test]
fn the_palette_is_small_and_keeps_its_own_colours() {
    let p = Palette::new(Classic::states(), &[]);
    assert!(p.colors.len() <= 255, "{}", p.colors.len());
    // Room to spare: nothing was cut.
    assert!(p.colors.len() < 250, "{}", p.colors.len());
    // A faint ray over a blue path stays blue-ish, not another state's colour.
    let blue = classic_color(State::GoToGoal);
    let over = mix(RAY_MISS, rgb(blue[0], blue[1], blue[2]), 0.5);
    let mut out = [0u8; 4];
    p.quantize(&over, &mut out);
    for s in [State::SlideRight, State::SlideLeft, State::AvoidObstacles] {
        let c = classic_color(s);
        for under in [WHITE, OBSTACLE_FILL] {
            for a in [0.25, 0.5, 0.75] {
                assert_ne!(out, mix(rgb(c[0], c[1], c[2]), under, a), "{s}");
            }
        }
    }
    let mut own = vec![
        WHITE,
        INK,
        RAY_HIT,
        RAY_MISS,
        ARROW,
        OBSTACLE_FILL,
        goal_tint(),
    ];
    for s in State::ALL {
        let c = classic_color(s);
        own.push(rgb(c[0], c[1], c[2]));
        own.push(state_tint(c));
    }
    for c in own {
        let mut out = [0u8; 4];
        p.quantize(&c, &mut out);
        assert_eq!(out, c);
    }
    // Anything else becomes some palette colour.
    let mut out = [0u8; 4];
    p.quantize(&[1, 2, 3, 255], &mut out);
    assert!(p.colors.contains(&out));
}

#[test]
fn the_oracles_shortest_path_is_in_the_animation_when_given_and_changes_nothing_when_not() {
    use image::AnimationDecoder;
    let (map, robot, result) = crate::plot::png::tests::two_robots();
    let options = GifOptions {
        max_frames: 10,
        ..GifOptions::default()
    };
    let robots = std::slice::from_ref(&robot);
    let plain = render_robots_gif(&map, robots, &result, &options).unwrap();
    let none =
        render_robots_gif_with_shortest(&map, robots, &result, &options, &[Vec::new()]).unwrap();
    assert_eq!(
        plain, none,
        "no path: the animation as it was, byte for byte"
    );
    // A made-up path across the lower part of the view, away from the robots.
    let movie = Movie::new(&map, robots, &result, &options, &[]).unwrap();
    let w = movie.proj.view.world;
    let y = w.y0 + 0.08 * (w.y1 - w.y0);
    let path = vec![vec![
        [w.x0 + 0.1 * (w.x1 - w.x0), y],
        [w.x0 + 0.6 * (w.x1 - w.x0), y],
    ]];
    let gif = render_robots_gif_with_shortest(&map, robots, &result, &options, &path).unwrap();
    let last = |gif: &[u8]| -> image::RgbaImage {
        image::codecs::gif::GifDecoder::new(std::io::Cursor::new(gif))
            .unwrap()
            .into_frames()
            .map(|f| f.unwrap().into_buffer())
            .last()
            .unwrap()
    };
    // (Its legend item may take a line more, and the view less room.)
    let drawn = Movie::new(&map, robots, &result, &options, &path).unwrap();
    let at = drawn.proj.px([w.x0 + 0.35 * (w.x1 - w.x0), y]);
    let blue = |p: [u8; 3]| p == [SHORTEST[0], SHORTEST[1], SHORTEST[2]];
    let near = |img: &image::RgbaImage| crate::plot::png::tests::count_near(img, at, 10.0, blue);
    assert!(near(&last(&gif)) > 3, "the dashed path in the last frame");
    assert_eq!(near(&last(&plain)), 0);
    assert!(
        legend_items(&movie.states, true).len() == legend_items(&movie.states, false).len() + 1
    );
}
