//! How the mapper reports progress: an observer told of the tiles to come and
//! of each one done. The mapper ([`crate::tiles`]) only calls the observer;
//! the commands choose one: [`TileBar`] (a bar on stderr after a second of
//! work, never when quiet) or [`NoProgress`].

/// Told of a map's tiles as the mapper evaluates them.
pub trait TileProgress {
    /// Before the first tile: how many tiles the run evaluates.
    fn begin(&mut self, _total_tiles: usize) {}
    /// After each tile has gone to the sink.
    fn tile_done(&mut self) {}
    /// After the last tile.
    fn end(&mut self) {}
}

/// Tells nobody.
pub struct NoProgress;

impl TileProgress for NoProgress {}

/// A progress bar on stderr, drawn once the run has taken a second (counted
/// from the bar's creation) and never with `quiet`; cleared at the end.
pub struct TileBar {
    bar: Option<indicatif::ProgressBar>,
    quiet: bool,
    shown: bool,
    start: std::time::Instant,
}

impl TileBar {
    pub fn new(quiet: bool) -> TileBar {
        TileBar {
            bar: None,
            quiet,
            shown: false,
            start: std::time::Instant::now(),
        }
    }
}

impl TileProgress for TileBar {
    fn begin(&mut self, total_tiles: usize) {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total_tiles as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} tiles, {elapsed} elapsed, about {eta} left",
            )
            .expect("a valid template"),
        );
        self.bar = Some(bar);
    }

    fn tile_done(&mut self) {
        let Some(bar) = &self.bar else { return };
        bar.inc(1);
        if !self.quiet && !self.shown && self.start.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }

    fn end(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Drop for TileBar {
    fn drop(&mut self) {
        self.end();
    }
}
