//! The figures of the vehicle's path: seen from above, from the side along the track, and in
//! perspective, with the obstacles at their closest approach.

use super::common::{
    bounds, chart_2d, colour, draw_legend, legend_line, plot_pixels, stride, Chart2d, DrawResult,
    Figure, Trace, CIRCLE_POINTS, DRAW_POINTS, FONT, MARGIN, OBSTACLE_COLOUR, TRACK_COLOUR,
};
use crate::series::along_track_m;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Widens `(x, y)` bounds so that one metre is as long on both axes of a `pixels` plot area.
fn equal_aspect(x: (f64, f64), y: (f64, f64), pixels: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let per_pixel = ((x.1 - x.0) / pixels.0).max((y.1 - y.0) / pixels.1);
    let widen = |(lo, hi): (f64, f64), px: f64| {
        let mid = (lo + hi) / 2.0;
        (mid - per_pixel * px / 2.0, mid + per_pixel * px / 2.0)
    };
    (widen(x, pixels.0), widen(y, pixels.1))
}

/// The track through `waypoints` (projected on the chart): dashed, a cross at each waypoint.
fn draw_track<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    waypoints: Vec<(f64, f64)>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    chart
        .draw_series(DashedLineSeries::new(
            waypoints.clone(),
            8,
            6,
            TRACK_COLOUR.stroke_width(2),
        ))?
        .label("track")
        .legend(legend_line(TRACK_COLOUR));
    chart.draw_series(
        waypoints
            .iter()
            .map(|p| Cross::new(*p, 8, TRACK_COLOUR.stroke_width(2))),
    )?;
    Ok(())
}

/// An obstacle's section of `radius` about `centre`, filled, outlined in the colour of the
/// run that passed it.
fn draw_obstacle<DB: DrawingBackend>(
    chart: &mut Chart2d<'_, DB>,
    centre: (f64, f64),
    radius: f64,
    run: RGBColor,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let ring = circle(centre, radius);
    chart.draw_series(std::iter::once(Polygon::new(
        ring.clone(),
        OBSTACLE_COLOUR.mix(0.25).filled(),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(ring, run.stroke_width(1))))?;
    Ok(())
}

/// A circle of `radius` about `centre` as a closed polyline.
fn circle(centre: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=CIRCLE_POINTS)
        .map(|i| {
            let a = i as f64 / CIRCLE_POINTS as f64 * std::f64::consts::TAU;
            (centre.0 + radius * a.cos(), centre.1 + radius * a.sin())
        })
        .collect()
}

pub(super) fn top<DB: DrawingBackend>(traces: &[Trace], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let main = traces[0].analysis;
    // Horizontal: east (y), vertical: north (x).
    let mut east = Vec::new();
    let mut north = Vec::new();
    for t in traces {
        east.extend(t.analysis.series.position_m.iter().map(|p| p[1]));
        north.extend(t.analysis.series.position_m.iter().map(|p| p[0]));
        for c in &t.analysis.closest {
            east.extend([c.obstacle_m[1] - c.radius_m, c.obstacle_m[1] + c.radius_m]);
            north.extend([c.obstacle_m[0] - c.radius_m, c.obstacle_m[0] + c.radius_m]);
        }
    }
    east.extend(main.waypoints_m.iter().map(|w| w[1]));
    north.extend(main.waypoints_m.iter().map(|w| w[0]));
    let (x, y) = equal_aspect(
        bounds(east.into_iter(), 0.05),
        bounds(north.into_iter(), 0.05),
        plot_pixels(Figure::Top.size()),
    );
    let mut chart = chart_2d(root, "Path from above (north up)", x, y)?;
    chart
        .configure_mesh()
        .x_desc("east y (m)")
        .y_desc("north x (m)")
        .label_style((FONT, 14))
        .draw()?;
    draw_track(
        &mut chart,
        main.waypoints_m.iter().map(|w| (w[1], w[0])).collect(),
    )?;
    for (i, t) in traces.iter().enumerate() {
        for c in &t.analysis.closest {
            let centre = (c.obstacle_m[1], c.obstacle_m[0]);
            draw_obstacle(&mut chart, centre, c.radius_m, colour(i))?;
            chart.draw_series(std::iter::once(Circle::new(
                (c.vehicle_m[1], c.vehicle_m[0]),
                4,
                colour(i).filled(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("obstacle {} at {:.1} s", c.obstacle_id, c.at_time_s),
                (c.obstacle_m[1], c.obstacle_m[0]),
                (FONT, 13),
            )))?;
        }
        let path: Vec<(f64, f64)> = stride(&t.analysis.series.position_m, DRAW_POINTS)
            .iter()
            .map(|p| (p[1], p[0]))
            .collect();
        chart
            .draw_series(LineSeries::new(path, colour(i).stroke_width(2)))?
            .label(t.label.clone())
            .legend(legend_line(colour(i)));
    }
    draw_legend(&mut chart)
}

pub(super) fn side<DB: DrawingBackend>(
    traces: &[Trace],
    root: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let main = traces[0].analysis;
    let waypoints = &main.waypoints_m;
    let along_of = |p: &[f64; 3]| along_track_m(&Vector3::from(*p), waypoints);
    // Vertical: up is -depth, labelled as depth.
    let mut along = Vec::new();
    let mut up = Vec::new();
    for t in traces {
        along.extend(t.analysis.series.along_track_m.iter().copied());
        up.extend(t.analysis.series.position_m.iter().map(|p| -p[2]));
        for c in &t.analysis.closest {
            let a = along_of(&c.obstacle_m);
            along.extend([a - c.radius_m, a + c.radius_m]);
            up.extend([-c.obstacle_m[2] - c.radius_m, -c.obstacle_m[2] + c.radius_m]);
        }
    }
    along.extend(waypoints.iter().map(along_of));
    up.extend(waypoints.iter().map(|w| -w[2]));
    let (x, y) = equal_aspect(
        bounds(along.into_iter(), 0.05),
        bounds(up.into_iter(), 0.05),
        plot_pixels(Figure::Side.size()),
    );
    let mut chart = chart_2d(root, "Side view: depth along the track", x, y)?;
    chart
        .configure_mesh()
        .x_desc("along track (m)")
        .y_desc("depth (m)")
        .y_label_formatter(&|v| format!("{:.0}", -v))
        .label_style((FONT, 14))
        .draw()?;
    draw_track(
        &mut chart,
        waypoints.iter().map(|w| (along_of(w), -w[2])).collect(),
    )?;
    for (i, t) in traces.iter().enumerate() {
        for c in &t.analysis.closest {
            let centre = (along_of(&c.obstacle_m), -c.obstacle_m[2]);
            draw_obstacle(&mut chart, centre, c.radius_m, colour(i))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("obstacle {}", c.obstacle_id),
                (along_of(&c.obstacle_m), -c.obstacle_m[2]),
                (FONT, 13),
            )))?;
        }
        let s = &t.analysis.series;
        let path: Vec<(f64, f64)> = stride(
            &s.along_track_m
                .iter()
                .zip(&s.position_m)
                .map(|(a, p)| (*a, -p[2]))
                .collect::<Vec<_>>(),
            DRAW_POINTS,
        );
        chart
            .draw_series(LineSeries::new(path, colour(i).stroke_width(2)))?
            .label(t.label.clone())
            .legend(legend_line(colour(i)));
    }
    draw_legend(&mut chart)
}

/// The oblique view: plot x is north, plot y is up (-depth), plot z is east.
pub(super) fn perspective<DB: DrawingBackend>(
    traces: &[Trace],
    root: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let main = traces[0].analysis;
    let view = |p: &[f64; 3]| (p[0], -p[2], p[1]);
    let mut points: Vec<(f64, f64, f64)> = main.waypoints_m.iter().map(view).collect();
    for t in traces {
        points.extend(t.analysis.series.position_m.iter().map(view));
        for c in &t.analysis.closest {
            let (x, y, z) = view(&c.obstacle_m);
            let r = c.radius_m;
            points.extend([(x - r, y - r, z - r), (x + r, y + r, z + r)]);
        }
    }
    let bx = bounds(points.iter().map(|p| p.0), 0.05);
    let by = bounds(points.iter().map(|p| p.1), 0.05);
    let bz = bounds(points.iter().map(|p| p.2), 0.05);
    // One scale on every axis: the widest span for all.
    let span = (bx.1 - bx.0).max(by.1 - by.0).max(bz.1 - bz.0);
    let cube = |(lo, hi): (f64, f64)| {
        let mid = (lo + hi) / 2.0;
        (mid - span / 2.0)..(mid + span / 2.0)
    };
    let mut chart = ChartBuilder::on(root)
        .caption("Path, track and obstacles in 3D", (FONT, 22))
        .margin(MARGIN)
        .build_cartesian_3d(cube(bx), cube(by), cube(bz))?;
    chart.with_projection(|mut p| {
        p.yaw = 0.7;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style((FONT, 13))
        .y_formatter(&|v| format!("{:.0}", -v))
        .max_light_lines(3)
        .draw()?;
    let track: Vec<(f64, f64, f64)> = main.waypoints_m.iter().map(view).collect();
    chart
        .draw_series(LineSeries::new(track, TRACK_COLOUR.stroke_width(2)))?
        .label("track (x north, y up = -depth, z east)")
        .legend(legend_line(TRACK_COLOUR));
    for (i, t) in traces.iter().enumerate() {
        for c in &t.analysis.closest {
            for ring in wire_sphere(view(&c.obstacle_m), c.radius_m) {
                chart.draw_series(LineSeries::new(ring, OBSTACLE_COLOUR.stroke_width(1)))?;
            }
            chart.draw_series(std::iter::once(Circle::new(
                view(&c.vehicle_m),
                4,
                colour(i).filled(),
            )))?;
        }
        let path: Vec<(f64, f64, f64)> = stride(&t.analysis.series.position_m, DRAW_POINTS)
            .iter()
            .map(view)
            .collect();
        chart
            .draw_series(LineSeries::new(path, colour(i).stroke_width(2)))?
            .label(t.label.clone())
            .legend(legend_line(colour(i)));
    }
    draw_legend(&mut chart)
}

/// Three great circles and two parallels of a sphere about `c` of radius `r`: a wire sphere.
fn wire_sphere(c: (f64, f64, f64), r: f64) -> Vec<Vec<(f64, f64, f64)>> {
    let ring = |f: &dyn Fn(f64) -> (f64, f64, f64)| -> Vec<(f64, f64, f64)> {
        (0..=CIRCLE_POINTS)
            .map(|k| f(k as f64 / CIRCLE_POINTS as f64 * std::f64::consts::TAU))
            .collect()
    };
    let s = std::f64::consts::FRAC_1_SQRT_2 * r;
    vec![
        ring(&|a| (c.0 + r * a.cos(), c.1 + r * a.sin(), c.2)),
        ring(&|a| (c.0 + r * a.cos(), c.1, c.2 + r * a.sin())),
        ring(&|a| (c.0, c.1 + r * a.cos(), c.2 + r * a.sin())),
        ring(&|a| (c.0 + s * a.cos(), c.1 + s, c.2 + s * a.sin())),
        ring(&|a| (c.0 + s * a.cos(), c.1 - s, c.2 + s * a.sin())),
    ]
}
