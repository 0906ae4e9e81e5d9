//! The serial line: a real port (19200 baud, 8 data bits, even parity,
//! 1 stop bit, raw) or a pseudo-terminal in simulation, where the emulator
//! holds the master side and the driver opens the slave path exactly as it
//! would open /dev/ttyUSB0.
use std::fs::{File, OpenOptions};
use std::io;
use std::os::fd::{AsRawFd, FromRawFd};
use std::os::unix::fs::OpenOptionsExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn check(rc: libc::c_int) -> io::Result<libc::c_int> {
    if rc < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(rc)
    }
}

/// Raw mode, 19200 8E1, reads that return after at most `timeout`. A
/// pseudo-terminal has no parity (the kernel drops PARENB and the C library
/// reports EINVAL): then 8N1, which is all a pty carries anyway.
pub fn configure(file: &File, timeout: Duration) -> io::Result<()> {
    match set_line(file, timeout, true) {
        Err(e) if e.raw_os_error() == Some(libc::EINVAL) => set_line(file, timeout, false),
        other => other,
    }
}

fn set_line(file: &File, timeout: Duration, parity: bool) -> io::Result<()> {
    let fd = file.as_raw_fd();
    // SAFETY: termios is plain data, filled by tcgetattr before use.
    unsafe {
        let mut t: libc::termios = core::mem::zeroed();
        check(libc::tcgetattr(fd, &mut t))?;
        libc::cfmakeraw(&mut t);
        t.c_cflag |= libc::CS8 | libc::CREAD | libc::CLOCAL;
        t.c_cflag &= !(libc::PARODD | libc::CSTOPB | libc::PARENB);
        if parity {
            t.c_cflag |= libc::PARENB;
            t.c_iflag |= libc::INPCK;
        } else {
            t.c_iflag &= !libc::INPCK;
        }
        t.c_cc[libc::VMIN] = 0;
        t.c_cc[libc::VTIME] = (timeout.as_millis() / 100).clamp(1, 255) as libc::cc_t;
        check(libc::cfsetispeed(&mut t, libc::B19200))?;
        check(libc::cfsetospeed(&mut t, libc::B19200))?;
        check(libc::tcsetattr(fd, libc::TCSANOW, &t))?;
    }
    Ok(())
}

/// Opens and configures the port at `path`.
pub fn open_port(path: &Path, timeout: Duration) -> io::Result<File> {
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .custom_flags(libc::O_NOCTTY)
        .open(path)?;
    configure(&file, timeout)?;
    Ok(file)
}

/// A pseudo-terminal pair: the master for the emulator, the slave path for
/// the driver. The emulator also keeps the slave open itself, so the line
/// survives a driver that closes and reopens it.
pub struct Pty {
    /// The master side.
    pub master: File,
    /// The slave side's path (/dev/pts/N).
    pub slave_path: PathBuf,
    _slave_keepalive: File,
}

impl Pty {
    /// Opens a new pair.
    pub fn open() -> io::Result<Self> {
        // SAFETY: standard pty set-up; the fd is owned by the File below.
        let master = unsafe {
            let fd = check(libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY))?;
            let master = File::from_raw_fd(fd);
            check(libc::grantpt(fd))?;
            check(libc::unlockpt(fd))?;
            master
        };
        let mut name = [0 as libc::c_char; 128];
        // SAFETY: the buffer is large enough and NUL-terminated on success.
        let rc = unsafe { libc::ptsname_r(master.as_raw_fd(), name.as_mut_ptr(), name.len()) };
        if rc != 0 {
            return Err(io::Error::from_raw_os_error(rc));
        }
        // SAFETY: ptsname_r wrote a NUL-terminated string.
        let slave_path = PathBuf::from(
            unsafe { core::ffi::CStr::from_ptr(name.as_ptr()) }
                .to_string_lossy()
                .into_owned(),
        );
        let keepalive = open_port(&slave_path, Duration::from_millis(100))?;
        // SAFETY: as in configure(): raw mode on the master too.
        unsafe {
            let mut t: libc::termios = core::mem::zeroed();
            check(libc::tcgetattr(master.as_raw_fd(), &mut t))?;
            libc::cfmakeraw(&mut t);
            check(libc::tcsetattr(master.as_raw_fd(), libc::TCSANOW, &t))?;
        }
        Ok(Self {
            master,
            slave_path,
            _slave_keepalive: keepalive,
        })
    }
}

/// Waits up to `timeout` for `file` to be readable.
pub fn wait_readable(file: &File, timeout: Duration) -> io::Result<bool> {
    let mut pfd = libc::pollfd {
        fd: file.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd.
    match check(unsafe { libc::poll(&mut pfd, 1, timeout.as_millis() as libc::c_int) }) {
        Ok(n) => Ok(n > 0),
        // A signal (SIGTERM on the way to a clean stop) is not a failure.
        Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(false),
        Err(e) => Err(e),
    }
}
