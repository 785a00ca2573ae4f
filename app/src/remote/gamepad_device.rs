//! The station's gamepad, read straight from Linux's evdev (`/dev/input/event*`)
//! on a background thread, so that building needs no libudev (a gamepad crate's
//! build would). The [`GamepadHub`] holds the newest [`PadReading`] and the
//! operator's mapping, shared by both cursor panels.
//!
//! The reader keeps the first device with gamepad buttons (or, failing that,
//! joystick axes), normalises its axes to −1..1 with the ranges the kernel
//! reports, and notices it going away (ENODEV) as an unplug; with no pad open
//! it rescans for one. No device, or no permission to open one, is normal:
//! the hub then says why in its status line. Elsewhere than on Linux the hub
//! never finds a pad.

use crate::remote::gamepad_mapping::{GamepadMapping, PadState, load_mapping, save_mapping};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

/// The pad as last read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PadReading {
    pub state: PadState,
    /// The device's name while one is open.
    pub name: Option<String>,
    /// What the UI shows: the device, or why there is none.
    pub status: String,
}

/// The pad and its mapping, shared by the panels (and the reader thread).
pub struct GamepadHub {
    reading: Mutex<PadReading>,
    mapping: Mutex<GamepadMapping>,
    path: Option<PathBuf>,
    /// Why the saved mapping was not used, when it was not.
    load_note: Option<String>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl GamepadHub {
    /// A hub with no reader: whoever holds it publishes the readings (tests, replays).
    pub fn manual(mapping: GamepadMapping, path: Option<PathBuf>) -> Arc<Self> {
        let reading = PadReading { status: "no gamepad found".into(), ..Default::default() };
        Arc::new(Self { reading: Mutex::new(reading), mapping: Mutex::new(mapping), path, load_note: None })
    }

    /// The hub with the mapping saved at `path` (the built-in one where there is
    /// none or it is bad) and its reader thread, which ends with the hub.
    pub fn start(path: Option<PathBuf>) -> Arc<Self> {
        let (mapping, load_note) = match path.as_deref().map(load_mapping) {
            Some(Ok(m)) => (m, None),
            Some(Err(e)) => (GamepadMapping::builtin(), Some(format!("{e}; using the built-in mapping"))),
            None => (GamepadMapping::builtin(), None),
        };
        let device = mapping.device.clone();
        let reading = PadReading { status: "looking for a gamepad".into(), ..Default::default() };
        let hub = Arc::new(Self { reading: Mutex::new(reading), mapping: Mutex::new(mapping), path, load_note });
        reader::spawn(Arc::downgrade(&hub), device);
        hub
    }

    pub fn reading(&self) -> PadReading {
        lock(&self.reading).clone()
    }

    pub fn publish(&self, reading: PadReading) {
        *lock(&self.reading) = reading;
    }

    pub fn mapping(&self) -> GamepadMapping {
        lock(&self.mapping).clone()
    }

    pub fn set_mapping(&self, m: GamepadMapping) {
        *lock(&self.mapping) = m;
    }

    /// Where "Save mapping" writes; `None` without a settings folder.
    pub fn mapping_path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    pub fn load_note(&self) -> Option<&str> {
        self.load_note.as_deref()
    }

    /// Saves the mapping; the message names the file.
    pub fn save_mapping(&self) -> Result<String, String> {
        let path = self.path.as_deref().ok_or("no settings folder to save the mapping in ($HOME unset)")?;
        save_mapping(path, &self.mapping())?;
        Ok(format!("mapping saved to {}", path.display()))
    }
}

#[cfg(not(all(
    target_os = "linux",
    any(
        target_arch = "x86_64",
        target_arch = "x86",
        target_arch = "aarch64",
        target_arch = "arm",
        target_arch = "riscv64"
    )
)))]
mod reader {
    use super::{GamepadHub, PadReading};
    use crate::remote::gamepad_mapping::DeviceParams;
    use std::sync::Weak;

    pub fn spawn(hub: Weak<GamepadHub>, _: DeviceParams) {
        if let Some(hub) = hub.upgrade() {
            hub.publish(PadReading { status: "gamepads are read on Linux only".into(), ..Default::default() });
        }
    }
}

/// The evdev reader (linux/input.h). The ioctl numbers are the generic `_IOC`
/// layout these architectures share.
#[cfg(all(
    target_os = "linux",
    any(
        target_arch = "x86_64",
        target_arch = "x86",
        target_arch = "aarch64",
        target_arch = "arm",
        target_arch = "riscv64"
    )
))]
mod reader {
    use super::{GamepadHub, PadReading};
    use crate::remote::gamepad_mapping::{ABS_MAX, DeviceParams, KEY_MAX, PadState};
    use std::collections::{BTreeMap, BTreeSet};
    use std::fs::File;
    use std::io::{ErrorKind, Read};
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::OpenOptionsExt;
    use std::path::{Path, PathBuf};
    use std::sync::Weak;
    use std::time::Duration;

    const EV_SYN: u16 = 0x00;
    const EV_KEY: u16 = 0x01;
    const EV_ABS: u16 = 0x03;
    const SYN_REPORT: u16 = 0;
    const SYN_DROPPED: u16 = 3;
    const ABS_X: u16 = 0x00;
    const ABS_Y: u16 = 0x01;
    /// BTN_JOYSTICK..BTN_THUMBR: joystick and gamepad buttons.
    const BTN_JOYSTICK: u16 = 0x120;
    const BTN_GAMEPAD_LAST: u16 = 0x13e;
    /// Touchpads, tablets and touch screens report ABS_X/ABS_Y too.
    const NOT_A_STICK: [u16; 3] =
        [0x140 /* BTN_TOOL_PEN */, 0x145 /* BTN_TOOL_FINGER */, 0x14a /* BTN_TOUCH */];
    /// INPUT_PROP_ACCELEROMETER: a pad's motion sensor, a device of its own.
    const PROP_ACCELEROMETER: u16 = 0x06;
    const PROP_MAX: u16 = 0x1f;
    const NAME_LEN: usize = 256;
    const EVENT_SIZE: usize = std::mem::size_of::<libc::input_event>();
    /// Events read at once.
    const BATCH: usize = 64;

    const IOC_READ: u32 = 2;
    fn ioc_read(nr: u32, size: usize) -> u32 {
        (IOC_READ << 30) | ((size as u32) << 16) | (u32::from(b'E') << 8) | nr
    }

    fn ioctl_bytes(file: &File, request: u32, buf: &mut [u8]) -> std::io::Result<usize> {
        // SAFETY: the request reads at most buf.len() bytes (encoded in it) into buf.
        let n = unsafe { libc::ioctl(file.as_raw_fd(), request as _, buf.as_mut_ptr()) };
        if n < 0 { Err(std::io::Error::last_os_error()) } else { Ok(n as usize) }
    }

    /// A kernel bitmap (bit n in byte n / 8 on these little-endian-bitmap ioctls) as the codes set.
    fn bitmap(file: &File, nr: u32, max: u16) -> std::io::Result<BTreeSet<u16>> {
        let mut buf = vec![0u8; usize::from(max) / 8 + 1];
        ioctl_bytes(file, ioc_read(nr, buf.len()), &mut buf)?;
        Ok(bits(&buf))
    }

    fn bits(bytes: &[u8]) -> BTreeSet<u16> {
        (0..bytes.len() * 8).filter(|n| bytes[n / 8] & (1 << (n % 8)) != 0).map(|n| n as u16).collect()
    }

    /// A sysfs capability bitmap (`/sys/class/input/eventN/device/capabilities/key`):
    /// hex words of `usize` bits, the highest first.
    pub(super) fn sysfs_bits(text: &str) -> BTreeSet<u16> {
        let word_bits = usize::BITS as usize;
        let words: Vec<u64> = text.split_whitespace().rev().map(|w| u64::from_str_radix(w, 16).unwrap_or(0)).collect();
        let mut set = BTreeSet::new();
        for (i, w) in words.iter().enumerate() {
            for b in 0..word_bits.min(64) {
                if w & (1 << b) != 0 {
                    set.insert((i * word_bits + b) as u16);
                }
            }
        }
        set
    }

    /// A gamepad or joystick: 2 for gamepad buttons, 1 for stick axes alone, 0 for neither.
    pub(super) fn pad_rank(keys: &BTreeSet<u16>, abs: &BTreeSet<u16>, props: &BTreeSet<u16>) -> u8 {
        if props.contains(&PROP_ACCELEROMETER) || NOT_A_STICK.iter().any(|k| keys.contains(k)) {
            return 0;
        }
        if keys.range(BTN_JOYSTICK..=BTN_GAMEPAD_LAST).next().is_some() {
            2
        } else if abs.contains(&ABS_X) && abs.contains(&ABS_Y) {
            1
        } else {
            0
        }
    }

    /// `v` within `min..max` as −1..1.
    pub(super) fn normalise(v: i32, min: i32, max: i32) -> f64 {
        if max <= min {
            return 0.0;
        }
        (2.0 * (f64::from(v) - f64::from(min)) / (f64::from(max) - f64::from(min)) - 1.0).clamp(-1.0, 1.0)
    }

    /// (type, code, value) of each whole `struct input_event` in `buf`: they end in those three fields.
    pub(super) fn events(buf: &[u8]) -> impl Iterator<Item = (u16, u16, i32)> + '_ {
        buf.chunks_exact(EVENT_SIZE).map(|e| {
            let tail = &e[EVENT_SIZE - 8..];
            (
                u16::from_ne_bytes([tail[0], tail[1]]),
                u16::from_ne_bytes([tail[2], tail[3]]),
                i32::from_ne_bytes([tail[4], tail[5], tail[6], tail[7]]),
            )
        })
    }

    /// A pad's state as its events build it.
    #[derive(Default)]
    pub(super) struct Tracker {
        pub ranges: BTreeMap<u16, (i32, i32)>,
        pub keys: BTreeSet<u16>,
        pub state: PadState,
        /// Events were lost: ignore them until the next report, then read the state afresh.
        dropped: bool,
    }

    impl Tracker {
        /// Takes one event; true when a report completes (time to publish or resync).
        pub fn apply(&mut self, kind: u16, code: u16, value: i32) -> bool {
            match (kind, code) {
                (EV_SYN, SYN_DROPPED) => self.dropped = true,
                (EV_SYN, SYN_REPORT) => return true,
                _ if self.dropped => {}
                (EV_KEY, _) if value == 0 => {
                    self.state.buttons.remove(&code);
                }
                (EV_KEY, _) if self.keys.contains(&code) => {
                    self.state.buttons.insert(code);
                }
                (EV_ABS, _) => {
                    if let Some(&(min, max)) = self.ranges.get(&code) {
                        self.state.axes.insert(code, normalise(value, min, max));
                    }
                }
                _ => {}
            }
            false
        }

        pub fn take_dropped(&mut self) -> bool {
            std::mem::take(&mut self.dropped)
        }
    }

    struct Device {
        file: File,
        path: PathBuf,
        name: String,
        tracker: Tracker,
    }

    impl Device {
        /// The device at `path` when it is a pad: its rank, opened and read.
        fn open(path: &Path, session: u64) -> std::io::Result<Option<(u8, Device)>> {
            let file = std::fs::OpenOptions::new().read(true).custom_flags(libc::O_NONBLOCK).open(path)?;
            let keys = bitmap(&file, 0x20 + u32::from(EV_KEY), KEY_MAX)?;
            let abs = bitmap(&file, 0x20 + u32::from(EV_ABS), ABS_MAX)?;
            let props = bitmap(&file, 0x09, PROP_MAX).unwrap_or_default();
            let rank = pad_rank(&keys, &abs, &props);
            if rank == 0 {
                return Ok(None);
            }
            let mut name = vec![0u8; NAME_LEN];
            let n = ioctl_bytes(&file, ioc_read(0x06, NAME_LEN), &mut name).unwrap_or(0);
            let name = String::from_utf8_lossy(&name[..n.min(NAME_LEN)]).trim_end_matches('\0').trim().to_string();
            let name = if name.is_empty() { path.display().to_string() } else { name };
            let tracker = Tracker {
                keys,
                state: PadState { connected: true, session, ..Default::default() },
                ..Default::default()
            };
            let mut d = Device { file, path: path.to_path_buf(), name, tracker };
            d.resync(&abs)?;
            Ok(Some((rank, d)))
        }

        /// Reads the axes' ranges and values and the held buttons afresh.
        fn resync(&mut self, abs: &BTreeSet<u16>) -> std::io::Result<()> {
            for &code in abs {
                let mut info =
                    libc::input_absinfo { value: 0, minimum: 0, maximum: 0, fuzz: 0, flat: 0, resolution: 0 };
                let request = ioc_read(0x40 + u32::from(code), std::mem::size_of::<libc::input_absinfo>());
                // SAFETY: EVIOCGABS writes one input_absinfo into `info`.
                if unsafe { libc::ioctl(self.file.as_raw_fd(), request as _, &mut info) } < 0 {
                    continue;
                }
                self.tracker.ranges.insert(code, (info.minimum, info.maximum));
                self.tracker.state.axes.insert(code, normalise(info.value, info.minimum, info.maximum));
            }
            let held = bitmap(&self.file, 0x18, KEY_MAX)?;
            self.tracker.state.buttons = held.intersection(&self.tracker.keys).copied().collect();
            Ok(())
        }
    }

    /// What a scan found.
    enum Scan {
        Pad(Box<Device>),
        None(String),
    }

    /// The event devices by number, so event2 comes before event10.
    fn event_paths() -> std::io::Result<Vec<(u32, PathBuf)>> {
        let mut paths: Vec<(u32, PathBuf)> = std::fs::read_dir("/dev/input")?
            .filter_map(|e| e.ok())
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                Some((name.strip_prefix("event")?.parse().ok()?, e.path()))
            })
            .collect();
        paths.sort();
        Ok(paths)
    }

    /// Whether sysfs calls the unreadable device `eventN` a pad (sysfs is world-readable).
    fn sysfs_says_pad(n: u32) -> Option<String> {
        let dir = PathBuf::from(format!("/sys/class/input/event{n}/device"));
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).ok();
        let keys = sysfs_bits(&read("capabilities/key")?);
        let abs = sysfs_bits(&read("capabilities/abs").unwrap_or_default());
        let props = sysfs_bits(&read("properties").unwrap_or_default());
        (pad_rank(&keys, &abs, &props) > 0).then(|| read("name").unwrap_or_default().trim().to_string())
    }

    fn scan(session: u64) -> Scan {
        let paths = match event_paths() {
            Ok(p) => p,
            Err(e) => return Scan::None(format!("no gamepad found (/dev/input: {e})")),
        };
        let mut best: Option<(u8, Device)> = None;
        let mut refused = None;
        let mut unreadable = 0;
        for (n, path) in paths {
            match Device::open(&path, session) {
                Ok(Some((rank, d))) if best.as_ref().is_none_or(|(r, _)| rank > *r) => best = Some((rank, d)),
                Ok(_) => {}
                Err(e) if matches!(e.kind(), ErrorKind::PermissionDenied) => {
                    unreadable += 1;
                    if refused.is_none()
                        && let Some(name) = sysfs_says_pad(n)
                    {
                        refused = Some(format!(
                            "{} ({name}): permission denied (the station's user needs read access, e.g. the input group)",
                            path.display()
                        ));
                    }
                }
                // Gone between the listing and the open, or not an evdev device at all.
                Err(_) => {}
            }
        }
        match (best, refused) {
            (Some((_, d)), _) => Scan::Pad(Box::new(d)),
            (None, Some(why)) => Scan::None(why),
            (None, None) if unreadable > 0 => {
                Scan::None(format!("no gamepad found ({unreadable} input devices could not be opened)"))
            }
            (None, None) => Scan::None("no gamepad found".into()),
        }
    }

    pub fn spawn(hub: Weak<GamepadHub>, params: DeviceParams) {
        let spawned = std::thread::Builder::new().name("gamepad".into()).spawn(move || run(&hub, &params));
        if let Err(e) = spawned {
            eprintln!("touchline: no gamepad reader: {e}");
        }
    }

    fn publish(hub: &Weak<GamepadHub>, reading: PadReading) -> bool {
        hub.upgrade().map(|h| h.publish(reading)).is_some()
    }

    fn run(hub: &Weak<GamepadHub>, params: &DeviceParams) {
        let poll_ms = (params.poll_s * 1000.0).ceil().max(1.0) as libc::c_int;
        let rescan = Duration::from_secs_f64(params.rescan_s);
        let mut session = 0;
        loop {
            session += 1;
            let mut d = match scan(session) {
                Scan::Pad(d) => d,
                Scan::None(why) => {
                    if !publish(hub, PadReading { status: why, ..Default::default() }) {
                        return;
                    }
                    std::thread::sleep(rescan);
                    continue;
                }
            };
            let reading = |d: &Device| PadReading {
                state: d.tracker.state.clone(),
                name: Some(d.name.clone()),
                status: format!("{} ({})", d.name, d.path.display()),
            };
            if !publish(hub, reading(&d)) {
                return;
            }
            let why = loop {
                match read_some(&mut d, poll_ms) {
                    Ok(true) => {
                        if !publish(hub, reading(&d)) {
                            return;
                        }
                    }
                    Ok(false) => {
                        if hub.strong_count() == 0 {
                            return;
                        }
                    }
                    Err(why) => break why,
                }
            };
            if !publish(hub, PadReading { status: why, ..Default::default() }) {
                return;
            }
        }
    }

    /// Waits up to `poll_ms` and takes what arrived: true when the state changed,
    /// an error (why the pad is lost) when it went away.
    fn read_some(d: &mut Device, poll_ms: libc::c_int) -> Result<bool, String> {
        let name = d.name.clone();
        let lost = move |e: String| format!("{name} unplugged ({e})");
        let mut fd = libc::pollfd { fd: d.file.as_raw_fd(), events: libc::POLLIN, revents: 0 };
        // SAFETY: one valid pollfd.
        let n = unsafe { libc::poll(&mut fd, 1, poll_ms) };
        if n <= 0 {
            return Ok(false);
        }
        if fd.revents & (libc::POLLERR | libc::POLLHUP | libc::POLLNVAL) != 0 && fd.revents & libc::POLLIN == 0 {
            return Err(lost("the device hung up".into()));
        }
        let mut buf = [0u8; EVENT_SIZE * BATCH];
        let mut changed = false;
        loop {
            match d.file.read(&mut buf) {
                Ok(0) => return Err(lost("end of file".into())),
                Ok(n) => {
                    for (kind, code, value) in events(&buf[..n]) {
                        if d.tracker.apply(kind, code, value) {
                            changed = true;
                            if d.tracker.take_dropped() {
                                let abs: BTreeSet<u16> = d.tracker.ranges.keys().copied().collect();
                                d.resync(&abs).map_err(|e| lost(e.to_string()))?;
                            }
                        }
                    }
                }
                Err(e) if e.kind() == ErrorKind::WouldBlock => return Ok(changed),
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) if e.raw_os_error() == Some(libc::ENODEV) => return Err(lost("no such device".into())),
                Err(e) => return Err(lost(e.to_string())),
            }
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        fn event(kind: u16, code: u16, value: i32) -> Vec<u8> {
            let mut e = vec![0u8; EVENT_SIZE - 8];
            e.extend(kind.to_ne_bytes());
            e.extend(code.to_ne_bytes());
            e.extend(value.to_ne_bytes());
            e
        }

        #[test]
        fn events_decode_into_the_pad_state_and_a_drop_waits_for_the_report() {
            let mut t = Tracker { keys: [0x130, 0x136].into(), ..Default::default() };
            t.ranges.insert(ABS_X, (-32768, 32767));
            t.ranges.insert(0x02, (0, 255));
            let mut buf = Vec::new();
            for (k, c, v) in [(EV_ABS, ABS_X, -32768), (EV_ABS, 0x02, 255), (EV_KEY, 0x136, 1), (EV_KEY, 0x999, 1)] {
                buf.extend(event(k, c, v));
            }
            buf.extend(event(EV_SYN, SYN_REPORT, 0));
            buf.extend([0u8; 5]); // a partial event is no event
            let reports: Vec<bool> = events(&buf).map(|(k, c, v)| t.apply(k, c, v)).collect();
            assert_eq!(reports, [false, false, false, false, true]);
            assert_eq!(t.state.axis(ABS_X), -1.0);
            assert_eq!(t.state.axis(0x02), 1.0);
            assert_eq!(t.state.buttons, [0x136].into(), "a key the device does not report is ignored");
            t.apply(EV_KEY, 0x136, 2);
            assert!(t.state.buttons.contains(&0x136), "autorepeat keeps it held");
            t.apply(EV_SYN, SYN_DROPPED, 0);
            t.apply(EV_KEY, 0x136, 0);
            assert!(t.state.buttons.contains(&0x136), "ignored after a drop");
            assert!(t.apply(EV_SYN, SYN_REPORT, 0) && t.take_dropped());
            assert_eq!(normalise(128, 0, 255), 2.0 * 128.0 / 255.0 - 1.0);
            assert_eq!(normalise(5, 3, 3), 0.0);
        }

        #[test]
        fn pads_are_told_from_keyboards_touchpads_and_motion_sensors() {
            let set = |v: &[u16]| v.iter().copied().collect::<BTreeSet<u16>>();
            let none = set(&[]);
            assert_eq!(pad_rank(&set(&[0x130, 0x136]), &set(&[0, 1]), &none), 2);
            assert_eq!(pad_rank(&set(&[0x120]), &none, &none), 2, "a joystick's trigger");
            assert_eq!(pad_rank(&none, &set(&[0, 1]), &none), 1, "axes alone");
            assert_eq!(pad_rank(&set(&[30, 31, 32]), &none, &none), 0, "a keyboard");
            assert_eq!(pad_rank(&set(&[0x14a, 0x145]), &set(&[0, 1]), &none), 0, "a touchpad");
            assert_eq!(pad_rank(&none, &set(&[0, 1, 2]), &set(&[PROP_ACCELEROMETER])), 0, "a motion sensor");
            // sysfs: the lowest word last; BTN_SOUTH (0x130 = 304) is bit 48 of word 4 on 64 bits (an xpad's keys).
            let bits = sysfs_bits("7fdb000000000000 0 0 0 0");
            if usize::BITS == 64 {
                assert!(bits.contains(&0x130) && bits.contains(&0x136) && !bits.contains(&0x132), "an xpad: no BTN_C");
            }
            assert_eq!(sysfs_bits("3"), set(&[0, 1]));
        }

        #[test]
        fn a_scan_without_pads_or_permission_is_quiet() {
            // Whatever this machine has, a scan answers and never panics.
            match scan(1) {
                Scan::Pad(d) => assert!(!d.name.is_empty()),
                Scan::None(why) => assert!(!why.is_empty()),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hub_reports_no_pad_quietly_and_keeps_the_shared_mapping() {
        let dir = std::env::temp_dir().join(format!("touchline-gamepad-hub-{}", std::process::id()));
        let path = dir.join("gamepad.toml");
        let hub = GamepadHub::start(Some(path.clone()));
        assert!(hub.load_note().is_none(), "no file yet: the built-in mapping");
        let r = hub.reading();
        assert!(r.state.connected || !r.status.is_empty(), "{r:?}");
        let mut m = hub.mapping();
        m.dead_zone = 0.3;
        hub.set_mapping(m.clone());
        assert!(hub.save_mapping().unwrap().contains("gamepad.toml"));
        assert_eq!(load_mapping(&path).unwrap(), m);
        std::fs::write(&path, "dead_zone = \"wide\"").unwrap();
        let bad = GamepadHub::start(Some(path));
        assert!(bad.load_note().unwrap().contains("built-in"));
        assert_eq!(bad.mapping(), GamepadMapping::builtin());
        std::fs::remove_dir_all(&dir).unwrap();
        let manual = GamepadHub::manual(GamepadMapping::builtin(), None);
        assert!(manual.save_mapping().is_err(), "nowhere to save");
    }
}
