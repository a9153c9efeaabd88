//! Raw command-line arguments (clap). These types stay in the CLI module.

use super::error::CliError;
use crate::gearbox::Override;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// gearsweep: vibration spectra of planetary gearboxes, and sweeps over their designs.
#[derive(Debug, Parser)]
#[command(name = "gearsweep", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The A/B/C/D group of a planetary set, and why.
    Classify(ClassifyArgs),
    /// One design's spectral line table: the phenomenological model (amplitudes relative,
    /// dimensionless) or the lumped model (harmonic balance by default; amplitudes in N).
    Spectrum(SpectrumArgs),
    /// Every parameter path a gearbox file, `--set` or a sweep axis may use, with unit, type
    /// and default; as a Markdown table, or as a complete gearbox file to start from.
    Params(ParamsArgs),
    /// Run a sweep spec into a Parquet dataset directory.
    Run(RunArgs),
    /// Show what a sweep spec would run: jobs, groups, estimated rows and size.
    Plan(PlanArgs),
    /// Natural frequencies, multiplicities and mode families of the lumped model.
    Modes(ModesArgs),
    /// Figures (SVG or PNG): `spectrum` (a design's or a job's lines), and of a dataset `map`
    /// (a line over two parameters), `sensitivity` (Sobol' index bars), `dist` (box plots).
    Plot(PlotArgs),
    /// Done, failed and missing jobs of a dataset per shard; exit 1 while incomplete.
    Status(StatusArgs),
    /// Compare two datasets job by job and line by line; exit 1 when they differ.
    Diff(DiffArgs),
    /// Sobol' first-order and total indices of a line over a `saltelli` dataset (SALib's
    /// estimators and order).
    Sensitivity(SensitivityArgs),
    /// Count, mean and percentiles of a line's amplitude per group and parameter value.
    Summary(SummaryArgs),
    /// A design's sensor time signal and a tachometer channel (Parquet, WAV or CSV), of
    /// either model, tooth faults included, with optional noise.
    Signal(SignalArgs),
}

/// `params` arguments.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// Print the table in Markdown (the table of docs/reference/parameters.md).
    #[arg(long, conflicts_with = "toml")]
    pub markdown: bool,
    /// Print a complete gearbox file (every field of the preset, a comment line each) that
    /// `--gearbox FILE` accepts as it is.
    #[arg(long)]
    pub toml: bool,
    /// The preset --toml writes (default feki2017-case1).
    #[arg(long, value_name = "NAME", requires = "toml")]
    pub preset: Option<String>,
}

/// `signal` arguments.
#[derive(Debug, Args)]
pub struct SignalArgs {
    /// A built-in gearbox: feki2017-case1 or feki2017-case2.
    #[arg(long, conflicts_with_all = ["gearbox", "dataset"])]
    pub preset: Option<String>,
    /// A gearbox TOML file.
    #[arg(long, value_name = "FILE", conflicts_with = "dataset")]
    pub gearbox: Option<PathBuf>,
    /// Override a parameter of the preset or gearbox: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", conflicts_with = "dataset")]
    pub sets: Vec<Override>,
    /// A result dataset directory (with --job): the signal of that job's design, with the
    /// dataset's output range.
    #[arg(long, value_name = "DIR", requires = "job")]
    pub dataset: Option<PathBuf>,
    /// The job of --dataset.
    #[arg(long, value_name = "ID", requires = "dataset")]
    pub job: Option<u64>,
    /// The model: the phenomenological signal, or the lumped model's steady state (the
    /// harmonic balance's ring forces through the sensor window, in N; tooth faults
    /// included).
    #[arg(long, value_enum, default_value_t = ModelArg::Phenomenological)]
    pub model: ModelArg,
    /// Sample rate, Hz (an integer for WAV).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub rate: f64,
    /// Length, s.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub seconds: f64,
    /// Add white Gaussian noise at this signal-to-noise ratio, dB, relative to the mean power
    /// of the noise-free written samples (every line's power, not the fault lines' alone).
    #[arg(long, value_name = "DB", allow_negative_numbers = true)]
    pub noise_snr_db: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The output range (not with --dataset): the mesh vibration holds K harmonics and the
    /// stage-2 modulation of stage 1 L.
    #[command(flatten)]
    pub range: RangeArgs,
    /// The file: .parquet, .wav or .csv.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: PathBuf,
}

/// The line a dataset command reads.
#[derive(Debug, Args)]
pub struct LineArgs {
    /// The line: its orders K,Q,L (e.g. 1,0,0 for the stage's mesh line).
    #[arg(long, value_name = "K,Q,L", allow_hyphen_values = true)]
    pub line: String,
    /// The stage of the line.
    #[arg(long, default_value_t = 1)]
    pub stage: u8,
    /// The model whose rows are read (default: the dataset's only model). Amplitudes of the
    /// phenomenological model are relative (dimensionless), of the lumped model in N.
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Which value of the line is read.
    #[command(flatten)]
    pub value: ValueArgs,
}

/// Which value of a line's rows a dataset command reads, and of which sensor.
#[derive(Debug, Args)]
pub struct ValueArgs {
    /// `sensor`: what the sensor reads at the line's frequency (every row there summed,
    /// both stages and every label); `contribution`: the line's own.
    #[arg(long = "value", value_enum, default_value_t = ValueArg::Sensor)]
    pub value: ValueArg,
    /// The sensor whose rows are read (its index in sensor.angles_deg).
    #[arg(long, default_value_t = 0)]
    pub sensor: u8,
}

/// Which value of a line's row is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ValueArg {
    /// The sensor's reading at the line's frequency (`sensor_amplitude`).
    Sensor,
    /// The line's own contribution (`amplitude`).
    Contribution,
}

impl From<ValueArg> for crate::store::lines::LineValue {
    fn from(v: ValueArg) -> Self {
        match v {
            ValueArg::Sensor => crate::store::lines::LineValue::Sensor,
            ValueArg::Contribution => crate::store::lines::LineValue::Contribution,
        }
    }
}

/// What `sensitivity` analyses of the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MetricArg {
    /// The amplitude.
    Amplitude,
    /// The level in dB re the job's strongest line (-300 dB for a cancelled line).
    Db,
}

/// `sensitivity` arguments.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// A dataset of a `design = "saltelli"` sweep.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The line.
    #[command(flatten)]
    pub line: LineArgs,
    /// What is analysed.
    #[arg(long, value_enum, default_value_t = MetricArg::Amplitude)]
    pub metric: MetricArg,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `summary` arguments.
#[derive(Debug, Args)]
pub struct SummaryArgs {
    /// A dataset directory.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The line.
    #[command(flatten)]
    pub line: LineArgs,
    /// Also per value of this jobs column or parameter path (repeatable).
    #[arg(long, value_name = "PARAM")]
    pub by: Vec<String>,
    /// Keep only jobs with COLUMN=VALUE (repeatable; numbers within 1e-9 relative), e.g.
    /// --where stage1.ring_mesh_stiffness=1.2e9.
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `diff` arguments.
#[derive(Debug, Args)]
pub struct DiffArgs {
    /// The reference dataset.
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// The dataset compared with it.
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Relative tolerance of floating-point values.
    #[arg(long, default_value_t = 1e-9, value_name = "R")]
    pub rtol: f64,
    /// Amplitude differences below this fraction of the job's strongest line are ignored.
    #[arg(long, default_value_t = 1e-9, value_name = "F")]
    pub floor: f64,
    /// Phase tolerance, rad (phases of lines above 1e-6 of the strongest are compared).
    #[arg(long, default_value_t = 1e-6, value_name = "RAD")]
    pub phase_tol: f64,
    /// A jobs column not to compare (repeatable; elapsed_s is never compared).
    #[arg(long, value_name = "COLUMN")]
    pub ignore: Vec<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `status` arguments.
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// The dataset directory (`run --out`).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `plot` arguments.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The figure.
    #[command(subcommand)]
    pub what: PlotCommand,
}

/// The figures.
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// A line spectrum like the paper's Figs. 3-6, of a preset, a gearbox file or a job of a
    /// dataset; stems coloured by stage, the strongest lines labelled k,q,l.
    Spectrum(PlotSpectrumArgs),
    /// One line's amplitude over two swept parameters of a dataset, as a heatmap with the
    /// A/B/C/D regions marked.
    Map(PlotMapArgs),
    /// Bars of the Sobol' indices S1 and ST of a line with their 95% intervals (a
    /// `saltelli` dataset, as `gearsweep sensitivity`).
    Sensitivity(PlotSensitivityArgs),
    /// Box plots of a line's amplitude or level per group and per value of each --by column
    /// (as `gearsweep summary`): boxes p25-p75 with the median, whiskers p5-p95, the mean.
    Dist(PlotDistArgs),
}

/// `plot sensitivity` arguments.
#[derive(Debug, Args)]
pub struct PlotSensitivityArgs {
    /// A dataset of a `design = "saltelli"` sweep.
    #[arg(long, value_name = "DIR")]
    pub dataset: PathBuf,
    /// The line.
    #[command(flatten)]
    pub line: LineArgs,
    /// What is analysed.
    #[arg(long, value_enum, default_value_t = MetricArg::Amplitude)]
    pub metric: MetricArg,
    /// Figure size in pixels.
    #[arg(long, default_value = "1000x600", value_name = "WxH")]
    pub size: Size,
    /// The figure file: .svg or .png.
    #[arg(long, short, value_name = "FILE")]
    pub out: PathBuf,
}

/// `plot dist` arguments.
#[derive(Debug, Args)]
pub struct PlotDistArgs {
    /// A dataset directory.
    #[arg(long, value_name = "DIR")]
    pub dataset: PathBuf,
    /// The line.
    #[command(flatten)]
    pub line: LineArgs,
    /// Also per value of this jobs column or parameter path (repeatable).
    #[arg(long, value_name = "PARAM")]
    pub by: Vec<String>,
    /// Keep only jobs with COLUMN=VALUE (repeatable; numbers within 1e-9 relative).
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    /// The level in dB re each job's strongest line instead of the amplitude.
    #[arg(long)]
    pub db: bool,
    /// Figure size in pixels.
    #[arg(long, default_value = "1000x600", value_name = "WxH")]
    pub size: Size,
    /// The figure file: .svg or .png.
    #[arg(long, short, value_name = "FILE")]
    pub out: PathBuf,
}

/// Which models a spectrum table or figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlotModel {
    /// The analytic phenomenological model; amplitudes relative to the mean mesh stiffness
    /// (dimensionless).
    Phenomenological,
    /// The lumped-parameter model: the steady state by `lumped.method` (harmonic balance by
    /// default, or Newmark), the ring forces through the sensor window; amplitudes in N.
    Lumped,
    /// Both (a table: a section per model; a figure: phenomenological stems, lumped circles).
    Both,
}

impl PlotModel {
    /// Whether the figure shows model `m`.
    pub fn includes(self, m: crate::models::ModelKind) -> bool {
        use crate::models::ModelKind;
        matches!(
            (self, m),
            (PlotModel::Both, _)
                | (PlotModel::Phenomenological, ModelKind::Phenomenological)
                | (PlotModel::Lumped, ModelKind::Lumped)
        )
    }
}

/// A figure size `WIDTHxHEIGHT` in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub u32, pub u32);

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("'{s}' is not WIDTHxHEIGHT (e.g. 1200x600)");
        let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
        Ok(Size(
            w.trim().parse().map_err(|_| bad())?,
            h.trim().parse().map_err(|_| bad())?,
        ))
    }
}

/// `plot spectrum` arguments.
#[derive(Debug, Args)]
pub struct PlotSpectrumArgs {
    /// A built-in gearbox: feki2017-case1 or feki2017-case2.
    #[arg(long, conflicts_with_all = ["gearbox", "dataset"])]
    pub preset: Option<String>,
    /// A gearbox TOML file.
    #[arg(long, value_name = "FILE", conflicts_with = "dataset")]
    pub gearbox: Option<PathBuf>,
    /// Override a parameter of the preset or gearbox: PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", conflicts_with = "dataset")]
    pub sets: Vec<Override>,
    /// A result dataset directory (with --job): plot the lines stored for that job.
    #[arg(long, value_name = "DIR", requires = "job")]
    pub dataset: Option<PathBuf>,
    /// The job id within --dataset.
    #[arg(long, value_name = "ID", requires = "dataset")]
    pub job: Option<u64>,
    /// The models shown (a dataset shows those it holds for the job).
    #[arg(long, value_enum, default_value_t = PlotModel::Phenomenological)]
    pub model: PlotModel,
    /// The output range (not with --dataset: the dataset's lines are shown).
    #[command(flatten)]
    pub range: RangeArgs,
    /// The amplitude scale.
    #[command(flatten)]
    pub level: LevelArgs,
    /// How many of the strongest lines carry a k,q,l label.
    #[arg(long, default_value_t = 12, value_name = "N")]
    pub labels: usize,
    /// Only this stage's lines; without --around, its mesh harmonic --harmonic and the
    /// sidebands around it (like the paper's Figs. 3-6).
    #[arg(long, value_name = "S")]
    pub stage: Option<u8>,
    /// The mesh harmonic shown with --stage (and no --around).
    #[arg(long, default_value_t = 1, value_name = "K", requires = "stage")]
    pub harmonic: i32,
    /// Centre of the frequency window, Hz (with --span).
    #[arg(long, value_name = "HZ", requires = "span")]
    pub around: Option<f64>,
    /// Width of the frequency window, Hz (with --around).
    #[arg(long, value_name = "HZ", requires = "around")]
    pub span: Option<f64>,
    /// Figure size in pixels.
    #[arg(long, default_value = "1200x600", value_name = "WxH")]
    pub size: Size,
    /// The figure file: .svg or .png.
    #[arg(long, short, value_name = "FILE")]
    pub out: PathBuf,
}

/// Linear or dB amplitude.
#[derive(Debug, Args)]
pub struct LevelArgs {
    /// Amplitude in dB relative to the strongest line (spectrum) or cell (map).
    #[arg(long)]
    pub db: bool,
    /// Lowest level of the dB scale.
    #[arg(
        long,
        default_value_t = -80.0,
        value_name = "DB",
        allow_negative_numbers = true
    )]
    pub floor_db: f64,
}

/// How the jobs of one map cell are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Aggregate {
    /// The mean of the cell's jobs.
    Mean,
    /// The largest.
    Max,
    /// The smallest.
    Min,
}

/// `plot map` arguments.
#[derive(Debug, Args)]
pub struct PlotMapArgs {
    /// A result dataset directory.
    #[arg(long, value_name = "DIR")]
    pub dataset: PathBuf,
    /// The swept parameter along x: a jobs column (stage1_ring_teeth) or parameter path
    /// (stage1.ring_teeth).
    #[arg(long, value_name = "PARAM")]
    pub x: String,
    /// The swept parameter along y.
    #[arg(long, value_name = "PARAM")]
    pub y: String,
    /// The line: its orders K,Q,L (e.g. 1,0,0 for the stage's mesh line).
    #[arg(long, value_name = "K,Q,L", allow_hyphen_values = true)]
    pub line: String,
    /// The stage of the line.
    #[arg(long, default_value_t = 1)]
    pub stage: u8,
    /// The model whose rows are used.
    #[arg(long, value_enum, default_value_t = ModelArg::Phenomenological)]
    pub model: ModelArg,
    /// The amplitude scale.
    #[command(flatten)]
    pub level: LevelArgs,
    /// Which value of the line is read.
    #[command(flatten)]
    pub value: ValueArgs,
    /// How the jobs of a cell (other parameters swept too) are combined.
    #[arg(long, value_enum, default_value_t = Aggregate::Mean)]
    pub agg: Aggregate,
    /// Keep only jobs with COLUMN=VALUE (repeatable; numbers within 1e-9 relative), e.g.
    /// --where stage1_ring_mesh_stiffness=1e8.
    #[arg(long = "where", value_name = "COLUMN=VALUE")]
    pub filters: Vec<String>,
    /// Figure size in pixels.
    #[arg(long, default_value = "1200x700", value_name = "WxH")]
    pub size: Size,
    /// The figure file: .svg or .png.
    #[arg(long, short, value_name = "FILE")]
    pub out: PathBuf,
}

/// `modes` arguments.
#[derive(Debug, Args)]
pub struct ModesArgs {
    /// The gearbox.
    #[command(flatten)]
    pub gearbox: GearboxArgs,
    /// Print CSV (mode,frequency_hz,family).
    #[arg(long)]
    pub csv: bool,
}

/// `run` arguments.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The sweep spec (TOML).
    pub spec: PathBuf,
    /// The dataset directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Worker threads (default: all cores). They also write the parts, so N threads keep N
    /// cores busy (a sync thread that only waits on the disk makes parts durable).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Continue an interrupted run of the same spec (starts fresh if DIR is empty).
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Replace an existing gearsweep dataset in DIR.
    #[arg(long)]
    pub overwrite: bool,
    /// Run shard K of N (0-based K): jobs with id mod N == K.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<crate::sweep::Shard>,
    /// No progress and no summary.
    #[arg(long)]
    pub quiet: bool,
}

/// `plan` arguments.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep spec (TOML).
    pub spec: PathBuf,
    /// Show only shard K of N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<crate::sweep::Shard>,
    /// The dataset directory the run will write, for the free-space check (default: the
    /// current directory).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Where the gearbox comes from, and overrides.
#[derive(Debug, Args)]
pub struct GearboxArgs {
    /// A built-in gearbox: feki2017-case1 or feki2017-case2.
    #[arg(long, conflicts_with = "gearbox", required_unless_present = "gearbox")]
    pub preset: Option<String>,
    /// A gearbox TOML file.
    #[arg(long, value_name = "FILE")]
    pub gearbox: Option<PathBuf>,
    /// Override a parameter: PATH=VALUE, VALUE a TOML value (repeatable),
    /// e.g. --set 'stage1.spacing_deg=[0, 118, 242]'.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<Override>,
}

/// Output range flags.
#[derive(Debug, Args)]
pub struct RangeArgs {
    /// Mesh harmonics k = 1..K (and the cross-stage lines k = 0, l = 1..L, of a stage with
    /// other-stage orders).
    #[arg(
        long,
        default_value_t = 3,
        value_name = "K",
        allow_negative_numbers = true
    )]
    pub harmonics: u32,
    /// Carrier sidebands q = -Q..Q.
    #[arg(
        long,
        default_value_t = 6,
        value_name = "Q",
        allow_negative_numbers = true
    )]
    pub sidebands: u32,
    /// Other-stage mesh orders l = -L..L: the stage-2 harmonics modulating stage 1 (and, in
    /// the lumped model, the stage-1 orders the shaft carries onto stage 2).
    #[arg(
        long,
        default_value_t = 3,
        value_name = "L",
        allow_negative_numbers = true
    )]
    pub intermod: u32,
    /// Fault orders r = -R..R of a stage with a sun or planet tooth fault.
    #[arg(
        long,
        default_value_t = 6,
        value_name = "R",
        allow_negative_numbers = true
    )]
    pub faults: u32,
}

/// `classify` arguments: a planetary set by its tooth counts and planets, or a stage of a
/// gearbox (`--preset`/`--gearbox`, `--stage`, `--set`).
#[derive(Debug, Args)]
pub struct ClassifyArgs {
    /// A built-in gearbox (feki2017-case1 or feki2017-case2): classify its stage --stage.
    #[arg(long, conflicts_with_all = CLASSIFY_SET_FLAGS)]
    pub preset: Option<String>,
    /// A gearbox TOML file: classify its stage --stage.
    #[arg(long, value_name = "FILE", conflicts_with_all = CLASSIFY_SET_FLAGS)]
    pub gearbox: Option<PathBuf>,
    /// Override a parameter of the preset or gearbox: PATH=VALUE (repeatable),
    /// e.g. --set 'stage1.spacing_deg=[0, 118, 242]'.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<Override>,
    /// The stage of --preset or --gearbox (default 1).
    #[arg(long, value_name = "S")]
    pub stage: Option<u8>,
    /// Ring teeth Zr.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present_any = ["preset", "gearbox"]
    )]
    pub ring_teeth: Option<i64>,
    /// Planet count N.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present_any = ["preset", "gearbox"]
    )]
    pub planets: Option<i64>,
    /// Planet angles in degrees, first 0, as --set writes them: '[0, 118, 242]' (the older
    /// 0,118,242 is read too). Default: equal spacing.
    #[arg(long, value_name = "[DEG, ...]", allow_hyphen_values = true)]
    pub spacing_deg: Option<Angles>,
    /// Sun teeth Zs: also check that the planets can be mounted.
    #[arg(long, allow_negative_numbers = true)]
    pub sun_teeth: Option<i64>,
    /// Planet teeth Zp (with --sun-teeth): also check the centre distance
    /// (|Zr - Zs - 2 Zp| <= 2, what profile shift absorbs) and that the planets clear each
    /// other.
    #[arg(long, allow_negative_numbers = true)]
    pub planet_teeth: Option<i64>,
    /// Largest deviation from equal spacing still called equal, degrees (default 1e-6, or the
    /// gearbox's classification.spacing_tol_deg).
    #[arg(long)]
    pub spacing_tol_deg: Option<f64>,
    /// Largest distance of gamma from an integer still called an integer (default 1e-6, or
    /// the gearbox's classification.phase_tol).
    #[arg(long)]
    pub phase_tol: Option<f64>,
}

/// The flags that describe a planetary set directly (not with --preset or --gearbox).
const CLASSIFY_SET_FLAGS: [&str; 6] = [
    "gearbox",
    "ring_teeth",
    "planets",
    "spacing_deg",
    "sun_teeth",
    "planet_teeth",
];

/// A list of planet angles, degrees: a TOML list `[0, 118, 242]` (as `--set` takes it) or,
/// for compatibility, comma-separated numbers `0,118,242`.
#[derive(Debug, Clone, PartialEq)]
pub struct Angles(pub Vec<f64>);

impl std::str::FromStr for Angles {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim();
        let hint = "write the angles as a list, e.g. '[0, 118, 242]'";
        if t.starts_with('[') {
            let v =
                crate::gearbox::overrides::parse_value(t).map_err(|e| format!("{e}; {hint}"))?;
            let items = v
                .as_array()
                .ok_or_else(|| format!("'{t}' is not a list; {hint}"))?;
            return items
                .iter()
                .map(|x| {
                    x.as_float()
                        .or_else(|| x.as_integer().map(|i| i as f64))
                        .ok_or_else(|| format!("'{x}' in '{t}' is not a number; {hint}"))
                })
                .collect::<Result<_, _>>()
                .map(Angles);
        }
        t.split(',')
            .map(|x| {
                x.trim()
                    .parse::<f64>()
                    .map_err(|_| format!("'{}' in '{t}' is not a number; {hint}", x.trim()))
            })
            .collect::<Result<_, _>>()
            .map(Angles)
    }
}

/// Which model computes a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// The analytic phenomenological model (paper section 3); amplitudes relative to the
    /// mean mesh stiffness (dimensionless).
    Phenomenological,
    /// The lumped-parameter model (paper section 2): the steady state by `lumped.method`
    /// (harmonic balance by default, or Newmark), the ring forces through the sensor window;
    /// amplitudes in N.
    Lumped,
}

impl From<ModelArg> for crate::models::ModelKind {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Phenomenological => crate::models::ModelKind::Phenomenological,
            ModelArg::Lumped => crate::models::ModelKind::Lumped,
        }
    }
}

/// `spectrum` arguments.
#[derive(Debug, Args)]
pub struct SpectrumArgs {
    /// The gearbox.
    #[command(flatten)]
    pub gearbox: GearboxArgs,
    /// The model; `both` prints a section per model (CSV: both models' rows, told apart by
    /// the `model` column).
    #[arg(long, value_enum, default_value_t = PlotModel::Phenomenological)]
    pub model: PlotModel,
    /// The output range.
    #[command(flatten)]
    pub range: RangeArgs,
    /// Print CSV (the sidebands columns) instead of a table.
    #[arg(long)]
    pub csv: bool,
    /// Omit the rows more than DB dB below the strongest line of the same model and stage
    /// (60 and -60 both mean 60 dB below; table and CSV).
    #[arg(long, value_name = "DB", allow_negative_numbers = true)]
    pub threshold_db: Option<f64>,
    /// Also print lines cancelled by the planet phasing (phasing factor zero to rounding).
    #[arg(long)]
    pub all: bool,
}

/// Parses a `--line K,Q,L` value.
pub(crate) fn parse_line(s: &str) -> Result<(i32, i32, i32), CliError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        CliError::usage(format!(
            "--line '{s}': give the orders K,Q,L, e.g. 1,0,0 or 2,-3,1"
        ))
    };
    if parts.len() != 3 {
        return Err(bad());
    }
    let n = |p: &str| p.parse::<i32>().map_err(|_| bad());
    Ok((n(parts[0])?, n(parts[1])?, n(parts[2])?))
}
