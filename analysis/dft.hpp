#pragma once
// Fourier transforms of recorded displacements (paper Appendix A):
// F(omega(l)) = sum_{n=0}^{M-1} [x(n Delta) - x^0] e^{-i 2 pi l n / M}, omega(l) = 2 pi l / T.
// The gain needs one bin: StreamingDft accumulates it in O(1) memory with a rotating phasor that
// is re-anchored exactly every 1024 samples, and equals FFTW's bin (tests). Full spectra use FFTW.
#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

namespace grains {

class StreamingDft {
  public:
    // Bin at angular frequency omega for samples spaced delta apart.
    StreamingDft(double omega, double delta)
        : cs_(std::cos(omega * delta)), sn_(-std::sin(omega * delta)), w_(omega * delta) {}

    // Real arithmetic: std::complex's operator* checks for infinities on every call.
    void add(double x) {
        re_ += x * pr_;
        im_ += x * pi_;
        advance();
    }
    // Two signals sampled together (value() and value2()): one phasor turn for both, the same
    // bits as two bins fed one signal each.
    void add(double x, double y) {
        re_ += x * pr_;
        im_ += x * pi_;
        re2_ += y * pr_;
        im2_ += y * pi_;
        advance();
    }
    std::complex<double> value() const { return {re_, im_}; }
    std::complex<double> value2() const { return {re2_, im2_}; }
    std::size_t samples() const { return n_; }

  private:
    void advance() {
        ++n_;
        if (n_ % kAnchor == 0) { // exact phase: no drift of the phasor over 1e7 samples
            pr_ = std::cos(w_ * static_cast<double>(n_));
            pi_ = -std::sin(w_ * static_cast<double>(n_));
        } else {
            const double r = pr_ * cs_ - pi_ * sn_;
            pi_ = pr_ * sn_ + pi_ * cs_;
            pr_ = r;
        }
    }

    static constexpr std::size_t kAnchor = 1024;
    double cs_, sn_, w_;
    double pr_ = 1.0, pi_ = 0.0, re_ = 0.0, im_ = 0.0, re2_ = 0.0, im2_ = 0.0;
    std::size_t n_ = 0;
};

// All bins l = 0 .. M/2 of the real signal x (FFTW, sign e^{-i}), and omega(l) = 2 pi l / (M
// delta).
struct FourierSpectrum {
    std::vector<double> omega;
    std::vector<std::complex<double>> f;
};
FourierSpectrum fourier_spectrum(const std::vector<double>& x, double delta);

} // namespace grains
